// libFuzzer target: the IMU reader, ReadImu, in the layout named by
// WHEELINS_FUZZ_IMU_FORMAT (fuzz/CMakeLists.txt builds it twice:
// fuzz_imu_binary with "wheelins_bin", 7 little-endian float64 per record,
// and fuzz_imu_text with "text"; docs/formats.md), once as configured by
// default and once dropping non-finite records and reading increments
// (imu_checks.h). fuzz_input.h states the contract.
#include "fuzz_input.h"
#include "wheelins/core/io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static wheelins::fuzz::MemoryFile file("imu");
  wheelins::ImuSource source;
  source.path = file.Write(data, size);
  source.format = WHEELINS_FUZZ_IMU_FORMAT;
  wheelins::fuzz::ExpectOnlyInputError([&] { wheelins::ReadImu(source); });
  source.drop_non_finite = true;
  source.increments = true;
  wheelins::fuzz::ExpectOnlyInputError([&] { wheelins::ReadImu(source); });
  return 0;
}
