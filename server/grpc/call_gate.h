// Admission of every RPC, before any work: the bearer token and its scope,
// the number of calls in flight, and a deadline for calls that came without one.
// - Token: metadata `authorization: Bearer <token>`, checked against a TokenTable when
//   one is set (--tokens-file). None -> UNAUTHENTICATED, an unknown token ->
//   UNAUTHENTICATED, a token without the method's scope -> PERMISSION_DENIED. Without
//   a table every call is admitted (the server then listens on loopback only).
// - Concurrency: at most max_in_flight admitted calls at once; one more is refused at
//   once with RESOURCE_EXHAUSTED, never queued (a queue would only grow under load).
// - Default deadline: a call without a deadline is cancelled (ServerContext::TryCancel)
//   once it has run default_deadline_s, so a client that opens a stream and never
//   finishes it cannot hold a slot for ever.
// Thread-safe.
#pragma once

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "server/grpc/token_table.h"

namespace silhouette {

class CallGate {
 public:
  struct Params {
    // Calls admitted at once. Ours: the 2-core benchmark machine serves ~4 recognitions
    // in parallel before latency only grows; 64 leaves room for slow clients while
    // bounding memory (a scan request holds up to ~100 MB while it runs).
    int max_in_flight = 64;
    // Seconds a call without a deadline may run (0: no limit). Ours: 600 covers a
    // training of a class with thousands of examples (~minutes) and ends forgotten
    // streams.
    double default_deadline_s = 600;
  };

  // What Admit() returns: while it lives the call counts as in flight (and is watched
  // for the default deadline). Move-only.
  class Ticket {
   public:
    Ticket(Ticket&& other) noexcept;
    Ticket& operator=(Ticket&&) = delete;
    ~Ticket();
    bool ok() const { return status_.ok(); }
    const grpc::Status& status() const { return status_; }

   private:
    friend class CallGate;
    Ticket(CallGate* gate, grpc::Status status) : gate_(gate), status_(std::move(status)) {}
    CallGate* gate_ = nullptr;  // null when nothing is to be released
    grpc::Status status_;
    uint64_t watch_id_ = 0;  // 0: not watched for the default deadline
    std::chrono::steady_clock::time_point due_;
  };

  // `tokens` null: no authentication.
  CallGate(const Params& params, std::shared_ptr<const TokenTable> tokens);
  ~CallGate();
  CallGate(const CallGate&) = delete;
  CallGate& operator=(const CallGate&) = delete;

  // Admits `ctx`'s call to `method` ("Models.CreateClass", for messages) needing
  // `scope`, or says why not (see the file comment).
  Ticket Admit(grpc::ServerContext* ctx, Scope scope, const char* method);

  int in_flight() const { return in_flight_.load(); }
  bool authenticates() const { return tokens_ != nullptr; }

 private:
  void Release(Ticket* ticket);
  void WatchLoop();

  const Params params_;
  const std::shared_ptr<const TokenTable> tokens_;
  std::atomic<int> in_flight_{0};
  std::mutex mu_;  // guards the members below
  std::condition_variable wake_;
  // Calls without a deadline: their contexts by watch id, and the ids by due time. An
  // id leaves `schedule_` when due or released, `watched_` only when released, so a
  // cancelled call's context is never touched after its call ended.
  std::map<uint64_t, grpc::ServerContext*> watched_;
  std::multimap<std::chrono::steady_clock::time_point, uint64_t> schedule_;
  uint64_t next_id_ = 1;
  bool stop_ = false;
  std::thread watcher_;
};

}  // namespace silhouette
