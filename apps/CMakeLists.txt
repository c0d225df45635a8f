# The `tactex` command: one small executable with subcommands.

# The default scene and the demo's pushes are embedded so `tactex demo` runs from any folder.
function(tactex_embed input function output_var)
  set(output ${CMAKE_CURRENT_BINARY_DIR}/${function}.cpp)
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${input} -DOUTPUT=${output} -DFUNCTION=${function}
            -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
    DEPENDS ${input} ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
    COMMENT "Embedding ${input}")
  set(${output_var} ${output} PARENT_SCOPE)
endfunction()
tactex_embed(${PROJECT_SOURCE_DIR}/configs/scenes/tabletop.yaml embeddedDefaultScene EMBEDDED_SCENE)
tactex_embed(${PROJECT_SOURCE_DIR}/configs/actions/tabletop_demo.yaml embeddedDemoActions EMBEDDED_ACTIONS)
tactex_embed(${PROJECT_SOURCE_DIR}/experiments/slurm/sweep.sbatch embeddedSweepSbatch EMBEDDED_SBATCH)

add_executable(tactex main.cpp explore_job.cpp capture_job.cpp import_job.cpp inspect_job.cpp perception_eval.cpp track_job.cpp scripted_pushes.cpp tracking_eval.cpp push_test_job.cpp noise_test_job.cpp view_bound_job.cpp plan_job.cpp refine_scans_job.cpp refine_job.cpp rocks_job.cpp rocks_pictures.cpp sweep_job.cpp experiment_job.cpp ${EMBEDDED_SCENE} ${EMBEDDED_ACTIONS} ${EMBEDDED_SBATCH})
target_include_directories(tactex PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# `tactex experiment NAME` finds its presets in the source tree unless --presets says otherwise.
target_compile_definitions(tactex PRIVATE TACTEX_PRESETS_DIR="${PROJECT_SOURCE_DIR}/configs/experiments")
target_link_libraries(tactex PRIVATE yaml-cpp tactex::experiments tactex::perception tactex::planning tactex::sim tactex::dep::opencv CLI11::CLI11 nlohmann_json::nlohmann_json)
tactex_warnings(tactex)
