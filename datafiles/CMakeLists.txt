# datafiles: where the shipped files (models/, web/) are found, installed or in the build tree.
# The compiled-in directories live in this one translation unit.
include(GNUInstallDirs)
add_library(semvtr_datafiles src/data_files.cpp)
target_include_directories(semvtr_datafiles PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(semvtr_datafiles PRIVATE
  SEMVTR_BUILD_DIR="${PROJECT_BINARY_DIR}"
  SEMVTR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SEMVTR_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/semvtr")
semvtr_options(semvtr_datafiles)
