mbemu_add_test(test_model SOURCES test_time.cpp LIBS mbemu::model)
