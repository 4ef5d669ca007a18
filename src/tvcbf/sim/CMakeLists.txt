# sim: the harnesses. run.h is the shared API (options, log, summary, the loop
# pieces and the dispatcher); planar_sim and arm_sim are the two robots' halves
# of the loop; motion, sensor faults and plants around them.
set(_tvcbf_sim_sources motion.cc scenario.cc run.cc planar_sim.cc sensor_faults.cc arm_sim.cc)
if(TVCBF_WITH_MUJOCO)
  list(APPEND _tvcbf_sim_sources mujoco_plant.cc)
else()
  list(APPEND _tvcbf_sim_sources mujoco_plant_unavailable.cc)
endif()
tvcbf_module(sim SOURCES ${_tvcbf_sim_sources} MODULES filter estimation kinematics baselines fcl)
if(TVCBF_WITH_MUJOCO)
  target_include_directories(tvcbf_sim SYSTEM PRIVATE ${TVCBF_MUJOCO_INCLUDE_DIR})
  target_link_libraries(tvcbf_sim PRIVATE ${TVCBF_MUJOCO_LIBRARY})
endif()
tvcbf_test(planar_sim_test SOURCES test/planar_sim_test.cc MODULES sim)
tvcbf_test(arm_sim_test SOURCES test/arm_sim_test.cc MODULES sim io DATA)
tvcbf_test(faults_test SOURCES test/faults_test.cc MODULES sim io DATA)
tvcbf_test(arm_sim_alloc_test SOURCES test/arm_sim_alloc_test.cc MODULES sim io ALLOC DATA)
