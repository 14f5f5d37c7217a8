# The single `ikeer` executable; each subcommand lives in its own file under tools/ikeer/.
file(GLOB ikeer_cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ikeer/*.cc)
add_executable(ikeer ${ikeer_cli_srcs})
# orocos-KDL: `ikeer bench` times its position IK as a peer (tools/ikeer/bench_kdl.h).
find_package(orocos_kdl REQUIRED)
# Whole archives: a plug-in may call any public function of the libraries, not only those
# the executable happens to use.
target_link_libraries(ikeer PRIVATE ikeer_builtins ikeer_curation ikeer_stages ikeer_curation_core ikeer_retarget
                      ikeer_io CLI11::CLI11 ${orocos_kdl_LIBRARIES} ikeer_warnings)
target_include_directories(ikeer SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
ikeer_link_whole(ikeer)
# Plug-ins (dlopen'ed shared libraries) resolve the registry symbols from the executable.
set_target_properties(ikeer PROPERTIES ENABLE_EXPORTS ON)
