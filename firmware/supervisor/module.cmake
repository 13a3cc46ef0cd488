target_sources(hlad_firmware PRIVATE ${CMAKE_CURRENT_LIST_DIR}/supervisor.cpp ${CMAKE_CURRENT_LIST_DIR}/minimal_risk.cpp)
