# Core configuration and data I/O tests (issue 2): ConfigReader/LoadRunConfig
# and the readers/writers of wheelins/core/io.h. Fixtures: tests/data/core_io.
wheelins_test(test_config SOURCES test_config.cc DEPS wheelins_core)
# The several-IMU run config, vehicle.yaml (issue 20).
wheelins_test(test_vehicle_config SOURCES test_vehicle_config.cc DEPS wheelins_core)
wheelins_test(test_io SOURCES test_io.cc DEPS wheelins_core)
wheelins_test(test_outage_schedule SOURCES test_outage_schedule.cc DEPS wheelins_core)
wheelins_test(test_geodesy SOURCES test_geodesy.cc DEPS wheelins_core)
wheelins_test(test_gnss_io SOURCES test_gnss_io.cc DEPS wheelins_core)
