# The extension proof (issue 18 item 4, docs/adding_a_factor.md): a
# barometric height added from outside ekf/ and smoother/ (tests/extension/)
# through the open registry, run by all three estimators. baro_source.cc is
# compiled into the test (an object file: its static registration is kept).
wheelins_test(test_extension_baro
  SOURCES extension/test_extension_baro.cc extension/baro_source.cc
  DEPS ekf smoother simulator)
# The code blocks of docs/adding_a_factor.md are those sources (DocsCode).
wheelins_test(test_docs_code SOURCES extension/test_docs_code.cc DEPS wheelins_core)
