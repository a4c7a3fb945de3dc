cmake_minimum_required(VERSION 3.18)

if(DEFINED SKBUILD_PROJECT_VERSION)
  set(DVF_VERSION ${SKBUILD_PROJECT_VERSION})
else()
  set(DVF_VERSION 0.1.0)
endif()
project(dvf_rt VERSION ${DVF_VERSION} LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# No -march=native: Debian's KDL is built for 16-byte Eigen alignment.
set(CMAKE_CXX_VISIBILITY_PRESET hidden)

option(DVF_BUILD_PYTHON "Build the pybind11 module" ON)
option(DVF_BUILD_TESTS "Build the C++ tests (GoogleTest, run by ctest)" ON)
# AddressSanitizer + UBSan on everything built here (the reliability suite fuzzes such a
# dvf-rtd: tests/test_reliability.py); any finding aborts the process.
option(DVF_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(DVF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr
                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # Under ASan Eigen stops trusting malloc's 16-byte alignment and frees through its own
  # aligned allocator, which would free KDL's (unsanitized) matrices wrongly: say it is aligned,
  # as it is in the library. (UBSan's vptr check is left out: it flags the dispatch of LCM
  # 1.3.1's C++ header, lcm-cpp-impl.hpp, on every message, and its reports stall the loop.)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

# ---- Dependencies ---------------------------------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(orocos_kdl 1.4 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)

# Debian's KDL config exports variables only; wrap them in a target.
find_library(DVF_KDL_LIBRARY NAMES ${orocos_kdl_LIBRARIES} REQUIRED)
add_library(dvf_kdl INTERFACE)
target_include_directories(dvf_kdl SYSTEM INTERFACE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(dvf_kdl INTERFACE ${DVF_KDL_LIBRARY} Eigen3::Eigen)

# One pinned generator for the C++ and the Python types: the one that matches the
# liblcm headers the C++ side compiles against (not a venv's lcm-gen from PyPI).
find_program(DVF_LCM_GEN lcm-gen PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
execute_process(COMMAND ${DVF_LCM_GEN} --version OUTPUT_VARIABLE _lcm_gen_version
                OUTPUT_STRIP_TRAILING_WHITESPACE)
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" _lcm_gen_version "${_lcm_gen_version}")
if(NOT _lcm_gen_version VERSION_EQUAL LCM_VERSION)
  message(FATAL_ERROR "lcm-gen ${DVF_LCM_GEN} is version '${_lcm_gen_version}' but liblcm is "
                      "${LCM_VERSION}; point DVF_LCM_GEN at the generator of the installed liblcm")
endif()

# ---- Core math: Eigen and KDL (urdfdom to read device files) ----------------
# One folder per layer (cpp/include/dvf_rt/<layer>/ mirrors cpp/src/<layer>/):
# common <- math <- reference <- control <- sim; device beside control; arm on device.
set(DVF_CORE_SOURCES
  cpp/src/common/check.cpp
  cpp/src/common/status.cpp
  cpp/src/common/version.cpp
  cpp/src/math/compliance.cpp
  cpp/src/math/se3.cpp
  cpp/src/reference/curve.cpp
  cpp/src/reference/curve_search.cpp
  cpp/src/reference/environment_state.cpp
  cpp/src/reference/measured_environment.cpp
  cpp/src/reference/measured_surface.cpp
  cpp/src/reference/projection.cpp
  cpp/src/reference/shapes.cpp
  cpp/src/reference/source.cpp
  cpp/src/reference/surface.cpp
  cpp/src/reference/surface_tracker.cpp
  cpp/src/control/controller.cpp
  cpp/src/control/delay_line.cpp
  cpp/src/control/servo_model.cpp
  cpp/src/control/proxy.cpp
  cpp/src/control/step.cpp
  cpp/src/cycle/rt_cycle.cpp
  cpp/src/device/estimator.cpp
  cpp/src/device/model.cpp
  cpp/src/device/virtual_device.cpp
  cpp/src/device/wrench_map.cpp
  cpp/src/arm/arm_model.cpp
  cpp/src/arm/twist_to_joints.cpp
  cpp/src/arm/workspace.cpp
  cpp/src/sim/arm_sim.cpp
  cpp/src/sim/device_run.cpp
  cpp/src/sim/operator_arm.cpp
  cpp/src/sim/simulator.cpp
  cpp/src/sim/wrench_profile.cpp
)
add_library(dvf_rt_core STATIC ${DVF_CORE_SOURCES})
target_include_directories(dvf_rt_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include)
target_link_libraries(dvf_rt_core PUBLIC Eigen3::Eigen dvf_kdl PRIVATE urdfdom::urdfdom_model)
target_compile_options(dvf_rt_core PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(dvf_rt_core PRIVATE
  DVF_RT_VERSION="${PROJECT_VERSION}" DVF_KDL_VERSION="${orocos_kdl_VERSION}")

# ---- LCM message types ----------------------------------------------------
set(DVF_LCM_TYPES
  command_t
  controller_config_t
  device_command_t
  ecg_t
  environment_t
  joint_state_t
  lcmt_panda_command
  lcmt_panda_status
  observation_t
  proxy_state_t
  status_t
)
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/lcmgen)
set(_lcm_files "")
set(_lcm_outputs ${_gen}/python/dvf_lcm/__init__.py)
foreach(t IN LISTS DVF_LCM_TYPES)
  list(APPEND _lcm_files ${CMAKE_CURRENT_SOURCE_DIR}/lcm_types/${t}.lcm)
  list(APPEND _lcm_outputs ${_gen}/cpp/dvf_lcm/${t}.hpp ${_gen}/python/dvf_lcm/${t}.py)
endforeach()
add_custom_command(
  OUTPUT ${_lcm_outputs}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${_gen}
  COMMAND ${DVF_LCM_GEN} -x --cpp-std c++11 --cpp-hpath ${_gen}/cpp -p --ppath ${_gen}/python
          ${_lcm_files}
  DEPENDS ${_lcm_files}
  COMMENT "lcm-gen ${_lcm_gen_version}: C++ and Python types"
  VERBATIM)
add_custom_target(dvf_lcm_gen ALL DEPENDS ${_lcm_outputs})

add_library(dvf_lcm_types INTERFACE)
add_dependencies(dvf_lcm_types dvf_lcm_gen)
target_include_directories(dvf_lcm_types INTERFACE ${_gen}/cpp)
target_link_libraries(dvf_lcm_types INTERFACE PkgConfig::LCM)
# lcm-gen's C++ encoders read a double through a uint64_t pointer (lcm_coretypes.h): with the
# encoder inlined at -O3, GCC's strict aliasing reads the field before it is stored (a k_p of 20
# went out as 0). Everything that includes the generated types is built without that rule.
target_compile_options(dvf_lcm_types INTERFACE -fno-strict-aliasing)

# ---- Daemon layer: LCM, threads, clocks -------------------------------------
add_executable(dvf-rt-lcm cpp/apps/lcm_tool.cpp)
target_link_libraries(dvf-rt-lcm PRIVATE dvf_rt_core dvf_lcm_types)
target_compile_options(dvf-rt-lcm PRIVATE -Wall -Wextra)
target_compile_definitions(dvf-rt-lcm PRIVATE DVF_LCM_GEN_VERSION="${_lcm_gen_version}")

# The real-time daemon dvf-rtd: toml++, CLI11 and readerwriterqueue from Debian.
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_path(DVF_RWQ_INCLUDE readerwriterqueue/readerwriterqueue.h REQUIRED)
find_package(Threads REQUIRED)
# HMAC-SHA256 of the authenticated bus (daemon/message_auth.hpp): Debian's libsodium.
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
# The daemon's tick (arbiter, safety, record, the steppable core) apart from its threads, LCM
# and OS set-up, so that the allocation check links it against its own core (below).
set(DVF_DAEMON_TICK_SOURCES
  cpp/src/daemon/clock.cpp
  cpp/src/daemon/clock_map.cpp
  cpp/src/daemon/clock_policy.cpp
  cpp/src/daemon/cycle_record.cpp
  cpp/src/daemon/daemon_core.cpp
  cpp/src/daemon/fake_bus.cpp
  cpp/src/daemon/input_arbiter.cpp
  cpp/src/daemon/loop_stats.cpp
  cpp/src/daemon/message_auth.cpp
  cpp/src/daemon/safety.cpp)
add_library(dvf_rt_daemon STATIC
  ${DVF_DAEMON_TICK_SOURCES}
  cpp/src/daemon/config.cpp
  cpp/src/daemon/daemon.cpp
  cpp/src/daemon/lcm_bus.cpp
  cpp/src/daemon/log_reader.cpp
  cpp/src/daemon/realtime_setup.cpp
  cpp/src/daemon/replay.cpp)
target_include_directories(dvf_rt_daemon SYSTEM PRIVATE ${DVF_RWQ_INCLUDE})
target_link_libraries(dvf_rt_daemon PUBLIC dvf_rt_core PkgConfig::SODIUM PRIVATE dvf_lcm_types
                      tomlplusplus::tomlplusplus Threads::Threads)
target_compile_options(dvf_rt_daemon PRIVATE -Wall -Wextra)
add_executable(dvf-rtd cpp/apps/dvf_rtd.cpp)
target_link_libraries(dvf-rtd PRIVATE dvf_rt_daemon CLI11::CLI11)
add_executable(dvf-rt-replay cpp/apps/replay_main.cpp)
target_link_libraries(dvf-rt-replay PRIVATE dvf_rt_daemon CLI11::CLI11)

# ---- Benchmarks ---------------------------------------------------------------
add_executable(dvf-rt-bench cpp/bench/bench_main.cpp)
# The KDL baselines call the solvers of the core's device workspace (cpp/src/device).
target_include_directories(dvf-rt-bench PRIVATE cpp/src)
target_link_libraries(dvf-rt-bench PRIVATE dvf_rt_core dvf_rt_daemon dvf_lcm_types)
# The allocation check (tests/test_realtime.py): a core built with Eigen's allocation guard
# (EIGEN_RUNTIME_NO_MALLOC, its assertion counted instead of fatal), and the same core with one
# hidden temporary in the estimator, on which the check must fail.
foreach(variant IN ITEMS rtcheck rtcheck-faulty)
  add_library(dvf_rt_core_${variant} STATIC EXCLUDE_FROM_ALL ${DVF_CORE_SOURCES})
  target_include_directories(dvf_rt_core_${variant} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include)
  target_link_libraries(dvf_rt_core_${variant} PUBLIC Eigen3::Eigen dvf_kdl
                        PRIVATE urdfdom::urdfdom_model)
  target_compile_definitions(dvf_rt_core_${variant} PUBLIC EIGEN_RUNTIME_NO_MALLOC
    PRIVATE DVF_RT_VERSION="${PROJECT_VERSION}" DVF_KDL_VERSION="${orocos_kdl_VERSION}")
  target_compile_options(dvf_rt_core_${variant} PUBLIC
    "SHELL:-include ${CMAKE_CURRENT_SOURCE_DIR}/cpp/apps/rtcheck_assert.hpp")
  add_executable(dvf-rt-${variant} cpp/apps/rtcheck.cpp ${DVF_DAEMON_TICK_SOURCES})
  target_include_directories(dvf-rt-${variant} PRIVATE cpp/src/daemon)
  target_include_directories(dvf-rt-${variant} SYSTEM PRIVATE ${DVF_RWQ_INCLUDE})
  target_link_libraries(dvf-rt-${variant} PRIVATE dvf_rt_core_${variant} dvf_lcm_types
                        PkgConfig::SODIUM)
endforeach()
target_compile_definitions(dvf_rt_core_rtcheck-faulty PRIVATE DVF_RT_INJECT_ALLOCATION)

# ---- C++ tests: what Python cannot reach (GoogleTest; ./dvf.sh test runs ctest) -----------
if(DVF_BUILD_TESTS)
  find_package(GTest 1.10 REQUIRED)
  include(GoogleTest)
  enable_testing()
  add_executable(dvf_rt_cpp_tests
    tests/cpp/test_adaptive_window.cpp
    tests/cpp/test_arm.cpp
    tests/cpp/test_arm_sim.cpp
    tests/cpp/test_cycle_clock.cpp
    tests/cpp/test_daemon_core.cpp
    tests/cpp/test_delay_line.cpp
    tests/cpp/test_step.cpp
    tests/cpp/test_workspace.cpp
    tests/cpp/test_device_momentum.cpp
    tests/cpp/test_estimator.cpp
    tests/cpp/test_input_arbiter.cpp
    tests/cpp/test_loop_safety.cpp
    tests/cpp/test_measured_environment.cpp
    tests/cpp/test_measured_surface.cpp
    tests/cpp/test_safety.cpp
    tests/cpp/test_clock_map.cpp
    tests/cpp/test_controller.cpp
    tests/cpp/test_messages.cpp
    tests/cpp/test_se3.cpp
    tests/cpp/test_seq_gate.cpp)
  # test_messages checks the daemon's pre-decode reads against lcm-gen's encoders.
  target_include_directories(dvf_rt_cpp_tests PRIVATE cpp/src/daemon)
  target_link_libraries(dvf_rt_cpp_tests PRIVATE dvf_rt_daemon dvf_lcm_types GTest::gtest_main)
  target_compile_definitions(dvf_rt_cpp_tests PRIVATE
    DVF_TEST_URDF="${CMAKE_CURRENT_SOURCE_DIR}/python/dvf_rt/data/phantom_omni.urdf"
    DVF_TEST_PANDA_URDF="${CMAKE_CURRENT_SOURCE_DIR}/python/dvf_rt/data/panda.urdf")
  gtest_discover_tests(dvf_rt_cpp_tests)
endif()

# ---- Python module (no LCM inside: the PyPI lcm wheel embeds its own liblcm) --
if(DVF_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(core
    cpp/bindings/module.cpp
    cpp/bindings/se3_py.cpp
    cpp/bindings/compliance_py.cpp
    cpp/bindings/reference_py.cpp
    cpp/bindings/controller_py.cpp
    cpp/bindings/device_py.cpp
    cpp/bindings/cycle_py.cpp
    cpp/bindings/source_py.cpp
    cpp/bindings/contract_py.cpp
    cpp/bindings/arm_py.cpp)
  target_link_libraries(core PRIVATE dvf_rt_core)
  target_compile_definitions(core PRIVATE PYBIND11_VERSION_STR="${pybind11_VERSION}")
  install(TARGETS core LIBRARY DESTINATION dvf_rt)
  install(TARGETS dvf-rt-lcm dvf-rt-bench dvf-rt-rtcheck dvf-rt-rtcheck-faulty dvf-rtd dvf-rt-replay
          RUNTIME DESTINATION dvf_rt/bin)
  # dvf-rtd on the venv's PATH too (scikit-build-core's scripts directory).
  install(TARGETS dvf-rtd RUNTIME DESTINATION ${SKBUILD_SCRIPTS_DIR})
  install(DIRECTORY ${_gen}/python/dvf_lcm/ DESTINATION dvf_rt/lcmtypes)
  # dvf-rt bench compiles its Pinocchio baseline with the suite's own timing and motion headers.
  install(FILES cpp/bench/timing.hpp cpp/bench/arm_trajectory.hpp DESTINATION dvf_rt/bench)
endif()
