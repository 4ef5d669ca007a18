# io: every file format. YAML/JSON -> the JSON tree, shapes and poses from
# JSON, scenario files, robot files, URDF (with collision meshes), and a run's output files.
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(urdfdom REQUIRED)
find_package(assimp REQUIRED)
find_package(tinyxml2 REQUIRED)
tvcbf_module(io SOURCES yaml.cc shape_json.cc urdf_loader.cc urdf_robot.cc mesh_file.cc robot_file.cc scenario_file.cc
                        run_output.cc atomic_file.cc
             MODULES sim kinematics hull PUBLIC_LIBS nlohmann_json::nlohmann_json
             PRIVATE_LIBS yaml-cpp urdfdom::urdfdom_model assimp::assimp tinyxml2::tinyxml2)
tvcbf_test(robot_file_test SOURCES test/robot_file_test.cc MODULES io DATA)
tvcbf_test(scenario_file_test SOURCES test/scenario_file_test.cc MODULES io DATA)
tvcbf_test(urdf_robot_test SOURCES test/urdf_robot_test.cc MODULES io fcl DATA)
