add_executable(penumbra_app main.cpp render_command.cpp render_options.cpp compare_command.cpp color_command.cpp
  convert_command.cpp info_command.cpp progress.cpp signals.cpp distributed/same_inputs.cpp
  $<IF:$<BOOL:${PENUMBRA_MPI}>,distributed/world_mpi.cpp,distributed/world_single.cpp>)
set_target_properties(penumbra_app PROPERTIES OUTPUT_NAME penumbra)
target_link_libraries(penumbra_app PRIVATE penumbra penumbra_color Boost::program_options TBB::tbb
                      nlohmann_json::nlohmann_json)
# Renders across processes (app/distributed/world.h) when built with MPI.
if(PENUMBRA_MPI)
  target_link_libraries(penumbra_app PRIVATE MPI::MPI_CXX)
endif()
# Plugins (PENUMBRA_PLUGIN_PATH) resolve Penumbra's functions against the program itself.
set_target_properties(penumbra_app PROPERTIES ENABLE_EXPORTS ON)
install(TARGETS penumbra_app RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
