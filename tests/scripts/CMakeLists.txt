# scripts/kiosk-demo.sh as a newcomer runs it: one simulated session on this build tree's
# binaries, from a photo of the template sheet to the printed file and its claim ticket. It
# fails unless the printer received the build's model byte for byte.
add_test(NAME KioskDemo.OneSessionFromAPhotoToAPrintedTicket
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/kiosk-demo.sh ${PROJECT_BINARY_DIR}/kiosk-demo
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(KioskDemo.OneSessionFromAPhotoToAPrintedTicket PROPERTIES
  ENVIRONMENT "BUILD_DIR=${PROJECT_BINARY_DIR}" TIMEOUT 600)
