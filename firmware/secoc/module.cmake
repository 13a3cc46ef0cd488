# SecOC: AES-128 (bitsliced), CMAC, the freshness manager and the key slot (firmware/secoc/).
target_sources(hlad_firmware PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/aes128.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cmac.cpp
  ${CMAKE_CURRENT_LIST_DIR}/secoc.cpp
  ${CMAKE_CURRENT_LIST_DIR}/key_slot.cpp)
