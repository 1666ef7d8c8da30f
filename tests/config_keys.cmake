# Every configuration key named in a message of the sources is documented in
# docs/config.md (issue 12).
wheelins_test(test_config_keys SOURCES test_config_keys.cc DEPS)
