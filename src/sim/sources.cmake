# Sources of mbemu::sim (listed explicitly).
list(APPEND MBEMU_SIM_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/frames.cpp
  ${CMAKE_CURRENT_LIST_DIR}/nav_buffer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/error_model.cpp
  ${CMAKE_CURRENT_LIST_DIR}/yaml_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/preset.cpp
  ${CMAKE_CURRENT_LIST_DIR}/beam_fan.cpp
  ${CMAKE_CURRENT_LIST_DIR}/acoustics.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ping_stages.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sonar.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scene_objects.cpp
  ${CMAKE_CURRENT_LIST_DIR}/water_column.cpp
  ${CMAKE_CURRENT_LIST_DIR}/water_column_yaml.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sim_config.cpp
  ${CMAKE_CURRENT_LIST_DIR}/soundings_csv.cpp)
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/preset.cpp PROPERTIES
  COMPILE_DEFINITIONS "MBEMU_SOURCE_CONFIG_DIR=\"${PROJECT_SOURCE_DIR}/config\";MBEMU_INSTALL_DATADIR=\"${CMAKE_INSTALL_DATADIR}\"")
