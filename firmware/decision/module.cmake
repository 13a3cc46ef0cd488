# Lane-change decision: APF trigger, cost, dynamic game, scene interpretation, state machine.
target_sources(hlad_firmware PRIVATE ${CMAKE_CURRENT_LIST_DIR}/game.cpp
                                     ${CMAKE_CURRENT_LIST_DIR}/decision.cpp)
