# Lane-change decision: the APF and its trigger, the scene interpretation, the abort rule's stop
# check, the safe-gap rule, the game (cost evaluation and equilibrium) and the state machine that
# slices it.
target_sources(hlad_firmware PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/apf.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scene.cpp
  ${CMAKE_CURRENT_LIST_DIR}/side_choice.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stop_check.cpp
  ${CMAKE_CURRENT_LIST_DIR}/gap_rule.cpp
  ${CMAKE_CURRENT_LIST_DIR}/game.cpp
  ${CMAKE_CURRENT_LIST_DIR}/game_setup.cpp
  ${CMAKE_CURRENT_LIST_DIR}/equilibrium.cpp
  ${CMAKE_CURRENT_LIST_DIR}/decision.cpp)
