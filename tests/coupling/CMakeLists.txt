lbdem_add_test(test_case_config SOURCES test_case_config.cpp LIBS lbdem_coupling LABELS unit)
lbdem_add_test(test_simulation SOURCES test_simulation.cpp
               LIBS lbdem_coupling nlohmann_json::nlohmann_json LABELS verification)
