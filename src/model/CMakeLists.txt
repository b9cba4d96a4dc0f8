mbemu_library(model SOURCES time.cpp)
