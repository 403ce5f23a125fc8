# `cmake --install` and `cpack`: the binary in PREFIX/bin, the console and the detector models in
# PREFIX/share/semvtr (where semvtr looks: semvtr/datafiles/data_files.hpp).
include(GNUInstallDirs)
set(SEMVTR_INSTALL_DATA ${CMAKE_INSTALL_DATADIR}/semvtr)
set(SEMVTR_DEFAULT_MODEL_FILE ssd_mobilenet_v2_coco_lean.onnx)  # kSsdLeanModel

install(TARGETS semvtr RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/web/ DESTINATION ${SEMVTR_INSTALL_DATA}/web
  PATTERN node_modules EXCLUDE)

# models/ is git-ignored, derived by scripts/setup-models.sh: copied as found at install time,
# so a setup run after configuring is picked up; without it the install goes on and says so.
install(CODE "
  file(REAL_PATH \"${PROJECT_SOURCE_DIR}/models\" models)  # a checkout may link it: copy the files
  if(EXISTS \"\${models}/${SEMVTR_DEFAULT_MODEL_FILE}\")
    file(INSTALL \"\${models}/\" DESTINATION \"\${CMAKE_INSTALL_PREFIX}/${SEMVTR_INSTALL_DATA}/models\")
  else()
    message(WARNING \"semvtr: \${models}/${SEMVTR_DEFAULT_MODEL_FILE} is absent, so the detector models are \"
      \"not installed (semvtr detect and serve --drone bebop need them): run `bash scripts/setup-models.sh` \"
      \"in the checkout and install again, or put models/ in ~/.local/share/semvtr\")
  endif()")

# A .deb of the same tree under /usr; its Depends come from dpkg-shlibdeps on the binary.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME semvtr)
set(CPACK_PACKAGE_VENDOR "semvtr")
set(CPACK_PACKAGE_CONTACT "semvtr developers <semvtr@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "semantic visual teach and repeat for the Parrot Bebop 2 (server, browser console, detectors)")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_STRIP_FILES ON)
include(CPack)
