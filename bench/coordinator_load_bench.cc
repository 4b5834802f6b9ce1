// Load on a running coordinator, without process start-up in the figures: CLIENTS threads,
// each with its own channel, submit JOBS/CLIENTS tiny jobs (the part file, N perturbations,
// density 2) as fast as the coordinator accepts them, then wait until every job has ended and
// time one full paged ListJobs. Prints submit/s, jobs/s (submitted and ended) and the ListJobs
// time. Used by bench/cluster_load.sh; the figures are in docs/results.md.
//   coordinator_load_bench HOST:PORT PART.json JOBS CLIENTS [PERTURBATIONS]
#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "proto/convert.h"
#include "proto/tolgrasp.grpc.pb.h"

namespace v1 = ::tolgrasp::v1;
using Clock = std::chrono::steady_clock;

namespace {

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// Every job summary, page by page; returns how many and the seconds it took.
std::size_t ListAll(v1::Coordinator::Stub& stub, std::size_t* ended) {
  v1::ListJobsRequest request;
  request.set_page_size(1000);
  std::size_t count = 0;
  *ended = 0;
  for (;;) {
    grpc::ClientContext context;
    v1::ListJobsResponse page;
    const grpc::Status s = stub.ListJobs(&context, request, &page);
    if (!s.ok()) {
      std::fprintf(stderr, "ListJobs: %s\n", s.error_message().c_str());
      return count;
    }
    for (const v1::JobSummary& j : page.jobs()) {
      ++count;
      *ended += j.state() == v1::JOB_STATE_DONE || j.state() == v1::JOB_STATE_FAILED ||
                j.state() == v1::JOB_STATE_CANCELLED;
    }
    if (page.next_page_token().empty()) return count;
    request.set_page_token(page.next_page_token());
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s HOST:PORT PART.json JOBS CLIENTS [PERTURBATIONS]\n", argv[0]);
    return 2;
  }
  const std::string address = argv[1];
  const int jobs = std::stoi(argv[3]), clients = std::stoi(argv[4]);
  const std::uint32_t perturbations =
      argc > 5 ? static_cast<std::uint32_t>(std::stoul(argv[5])) : 20;
  tolgrasp::Result<std::string> text = tolgrasp::ReadTextFile(argv[2]);
  if (!text.ok()) return 2;
  tolgrasp::Result<v1::Part> part = tolgrasp::ParsePartJson(text.value(), argv[2]);
  if (!part.ok()) {
    std::fprintf(stderr, "%s\n", part.status().message().c_str());
    return 2;
  }
  v1::SubmitRequest request;
  *request.mutable_job()->mutable_part() = part.value();
  request.mutable_job()->set_perturbations(perturbations);
  request.mutable_job()->mutable_candidates()->set_density(2);
  request.set_client("coordinator_load_bench");

  std::atomic<int> next{0}, failed{0};
  const Clock::time_point start = Clock::now();
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c) {
    threads.emplace_back([&] {
      auto stub = v1::Coordinator::NewStub(grpc::CreateCustomChannel(
          address, grpc::InsecureChannelCredentials(), grpc::ChannelArguments()));
      while (next.fetch_add(1) < jobs) {
        grpc::ClientContext context;
        v1::SubmitResponse response;
        if (!stub->Submit(&context, request, &response).ok()) ++failed;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  const double submit_seconds = Since(start);

  auto stub =
      v1::Coordinator::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  std::size_t ended = 0;
  for (;;) {
    const std::size_t n = ListAll(*stub, &ended);
    if (ended >= n) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  const double end_seconds = Since(start);
  const Clock::time_point list_start = Clock::now();
  const std::size_t listed = ListAll(*stub, &ended);
  const double list_seconds = Since(list_start);
  std::printf("clients %d, jobs %d (%d refused)\n", clients, jobs, failed.load());
  std::printf("submit/s %.0f (%.2f s for all submits)\n", jobs / submit_seconds, submit_seconds);
  std::printf("jobs/s (submitted and ended) %.0f (%.2f s)\n", jobs / end_seconds, end_seconds);
  std::printf("ListJobs of %zu stored jobs (pages of 1000): %.3f s\n", listed, list_seconds);
  return failed.load() == 0 ? 0 : 1;
}
