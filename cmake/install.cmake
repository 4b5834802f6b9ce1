# `cmake --install` rules and the Debian package (CPack). Included from the top-level
# CMakeLists.txt when the programs are built (TOLGRASP_BUILD_SERVICES).
#   cmake --install build/ci --prefix /usr/local        # or DESTDIR=... for staging
#   (cd build/ci && cpack -G DEB)                        # tolgrasp_0.1.0_amd64.deb
# Layout (GNUInstallDirs, prefix /usr in the .deb):
#   bin/tolgrasp, bin/tolgrasp-worker, bin/tolgrasp-coordinator
#   share/doc/tolgrasp/       README.md, docs/*.md (+ images), help/*.txt (every --help text)
#   share/doc/tolgrasp/examples/   parts/ and jobs/ (the files the docs' commands use)
#   share/tolgrasp/deploy/    Dockerfile, compose.yaml, k8s/, slurm/tolgrasp.sbatch
# Tested by deploy/test/deb-install.sh (ctest -L deb): the .deb installs into a fresh Debian 12
# container with apt resolving its Depends, and `tolgrasp plan` there gives the host's result.
include(GNUInstallDirs)

install(TARGETS tolgrasp tolgrasp-worker tolgrasp-coordinator
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)
install(FILES deploy/Dockerfile deploy/compose.yaml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/tolgrasp/deploy)
install(DIRECTORY deploy/k8s deploy/slurm DESTINATION ${CMAKE_INSTALL_DATADIR}/tolgrasp/deploy
        USE_SOURCE_PERMISSIONS)

# The --help text of every program and every `tolgrasp` subcommand, written by the built
# programs themselves (so it cannot drift from them) into help/<program>[-<command>].txt.
set(tolgrasp_commands plan explain render import submit watch result cancel jobs workers cluster
    bench health bound compare sweep tradeoff)
set(help_dir ${PROJECT_BINARY_DIR}/help)
set(help_files ${help_dir}/tolgrasp.txt ${help_dir}/tolgrasp-worker.txt
    ${help_dir}/tolgrasp-coordinator.txt)
foreach(command ${tolgrasp_commands})
  list(APPEND help_files ${help_dir}/tolgrasp-${command}.txt)
endforeach()
add_custom_command(OUTPUT ${help_files}
  COMMAND ${CMAKE_COMMAND} -DTOLGRASP=$<TARGET_FILE:tolgrasp>
          -DWORKER=$<TARGET_FILE:tolgrasp-worker> -DCOORDINATOR=$<TARGET_FILE:tolgrasp-coordinator>
          -DOUT=${help_dir} "-DCOMMANDS=${tolgrasp_commands}"
          -P ${PROJECT_SOURCE_DIR}/cmake/write_help.cmake
  DEPENDS tolgrasp tolgrasp-worker tolgrasp-coordinator ${PROJECT_SOURCE_DIR}/cmake/write_help.cmake
  COMMENT "Writing every program's --help text" VERBATIM)
add_custom_target(tolgrasp_help ALL DEPENDS ${help_files})
install(FILES ${help_files} DESTINATION ${CMAKE_INSTALL_DOCDIR}/help)

# The Debian package: Depends computed by dpkg-shlibdeps from the installed binaries (the
# runtime library packages, e.g. libgrpc++1.51, libprotobuf32, libsqlite3-0, libcairo2), so it
# installs with apt on Debian 12 and needs no -dev package.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME tolgrasp)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "tolgrasp maintainers <tolgrasp@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "robust push-grasp planning for toleranced parts (CLI, gRPC worker and coordinator)")
set(CPACK_PACKAGE_DESCRIPTION
    "tolgrasp plans parallel-jaw push grasps that stay robust under the part's shape
tolerances, by Monte Carlo over part perturbations (Kehoe et al.). The package holds the
tolgrasp command (local planning, studies, cluster client), tolgrasp-worker and
tolgrasp-coordinator (the gRPC services for spreading a plan over many machines), the
documentation, examples and deployment files (container, Kubernetes, Slurm).")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_STRIP_FILES ON)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)
