add_executable(semvtr
  main.cpp
)
target_link_libraries(semvtr PRIVATE semvtr_core)
semvtr_options(semvtr)
