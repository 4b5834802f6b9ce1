# Deployment tests: the scripts in deploy/test/ run with the real tools (podman, Slurm, npm's
# Kubernetes schema validator, dpkg/apt). Each prints "SKIP: <reason>" and exits 77 where it
# cannot run (not root, a tool not installed, no cached base image, no registry), which ctest
# reports as skipped. Labels (all also carry `deploy`) and costs are in docs/operations.md:
#   ctest --test-dir build/ci -L deploy          # all five
#   ctest --test-dir build/ci -L container       # or slurm, k8s, deb, netns
# They share one RESOURCE_LOCK: two at once would compete for the same 2 cores and podman.
function(tolgrasp_deploy_test name label timeout script)
  add_test(NAME ${name} COMMAND ${PROJECT_SOURCE_DIR}/deploy/test/${script} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "deploy;${label}" TIMEOUT ${timeout}
    SKIP_RETURN_CODE 77 RESOURCE_LOCK tolgrasp_deploy)
endfunction()

tolgrasp_deploy_test(deploy_container_e2e container 900 container-e2e.sh ${PROJECT_BINARY_DIR})
tolgrasp_deploy_test(deploy_slurm_e2e slurm 300 slurm-e2e.sh ${PROJECT_BINARY_DIR})
tolgrasp_deploy_test(deploy_k8s_validate k8s 300 k8s-validate.sh)
tolgrasp_deploy_test(deploy_deb_install deb 900 deb-install.sh ${PROJECT_BINARY_DIR})
tolgrasp_deploy_test(deploy_netns_cluster netns 600 netns-cluster.sh ${PROJECT_BINARY_DIR})
