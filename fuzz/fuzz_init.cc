// Linked into every libFuzzer target of fuzz/ (docs/fuzzing.md): silences
// the readers' logging (warnings about gaps, dropped records), which at
// millions of inputs per run would dominate the time.
#include <glog/logging.h>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  FLAGS_minloglevel = google::GLOG_FATAL;
  return 0;
}
