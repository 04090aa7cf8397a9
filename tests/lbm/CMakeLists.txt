lbdem_add_test(test_stencil SOURCES test_stencil.cpp LIBS lbdem_lbm LABELS unit)
lbdem_add_test(test_units SOURCES test_units.cpp LIBS lbdem_lbm LABELS unit)
lbdem_add_test(test_channel_flows SOURCES test_channel_flows.cpp LIBS lbdem_lbm LABELS verification)
lbdem_add_test(test_conservation SOURCES test_conservation.cpp LIBS lbdem_lbm LABELS verification)
lbdem_add_test(test_decomposition SOURCES test_decomposition.cpp LIBS lbdem_lbm LABELS verification
               RANKS 2 4)
