#include "server/grpc/call_gate.h"

#include <optional>
#include <string>
#include <string_view>

namespace silhouette {
namespace {

// The bearer token of the call's metadata, if any.
std::optional<std::string_view> BearerToken(const grpc::ServerContext& ctx) {
  const auto& metadata = ctx.client_metadata();
  auto it = metadata.find("authorization");
  if (it == metadata.end()) return std::nullopt;
  const std::string_view value(it->second.data(), it->second.size());
  constexpr std::string_view kBearer = "Bearer ";
  if (value.substr(0, kBearer.size()) != kBearer) return std::string_view();
  return value.substr(kBearer.size());
}

bool HasDeadline(const grpc::ServerContext& ctx) {
  // gRPC reports "no deadline" as the far future.
  return ctx.deadline() < std::chrono::system_clock::now() + std::chrono::hours(24 * 365);
}

}  // namespace

CallGate::Ticket::Ticket(Ticket&& other) noexcept
    : gate_(other.gate_),
      status_(std::move(other.status_)),
      watch_id_(other.watch_id_),
      due_(other.due_) {
  other.gate_ = nullptr;
  other.watch_id_ = 0;
}

CallGate::Ticket::~Ticket() {
  if (gate_ != nullptr) gate_->Release(this);
}

CallGate::CallGate(const Params& params, std::shared_ptr<const TokenTable> tokens)
    : params_(params), tokens_(std::move(tokens)) {
  if (params_.default_deadline_s > 0) watcher_ = std::thread([this] { WatchLoop(); });
}

CallGate::~CallGate() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  wake_.notify_all();
  if (watcher_.joinable()) watcher_.join();
}

CallGate::Ticket CallGate::Admit(grpc::ServerContext* ctx, Scope scope, const char* method) {
  if (tokens_ != nullptr) {
    const std::optional<std::string_view> token = BearerToken(*ctx);
    if (!token) {
      return Ticket(nullptr, grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                                          "no bearer token: send metadata 'authorization: "
                                          "Bearer <token>' (silhouette --token)"));
    }
    if (token->empty() || !tokens_->Known(*token)) {
      return Ticket(nullptr,
                    grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "unknown bearer token"));
    }
    if (!tokens_->Grants(*token, scope)) {
      return Ticket(nullptr, grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                                          std::string(method) + " needs scope '" +
                                              ScopeName(scope) + "', which this token lacks"));
    }
  }
  if (in_flight_.fetch_add(1) >= params_.max_in_flight) {
    in_flight_.fetch_sub(1);
    return Ticket(nullptr, grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                                        "server busy: " + std::to_string(params_.max_in_flight) +
                                            " calls in flight (--max-concurrent-requests); "
                                            "retry later"));
  }
  Ticket ticket(this, grpc::Status::OK);
  if (params_.default_deadline_s > 0 && !HasDeadline(*ctx)) {
    const auto due = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(params_.default_deadline_s));
    std::lock_guard<std::mutex> lock(mu_);
    const bool first = schedule_.empty() || due < schedule_.begin()->first;
    ticket.watch_id_ = next_id_++;
    ticket.due_ = due;
    watched_.emplace(ticket.watch_id_, ctx);
    schedule_.emplace(due, ticket.watch_id_);
    if (first) wake_.notify_all();
  }
  return ticket;
}

void CallGate::Release(Ticket* ticket) {
  if (ticket->watch_id_ != 0) {
    std::lock_guard<std::mutex> lock(mu_);
    watched_.erase(ticket->watch_id_);
    auto [first, last] = schedule_.equal_range(ticket->due_);
    for (auto it = first; it != last; ++it) {
      if (it->second == ticket->watch_id_) {
        schedule_.erase(it);
        break;
      }
    }
  }
  in_flight_.fetch_sub(1);
}

void CallGate::WatchLoop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!stop_) {
    if (schedule_.empty()) {
      wake_.wait(lock);
      continue;
    }
    const auto due = schedule_.begin()->first;
    if (std::chrono::steady_clock::now() < due) {
      wake_.wait_until(lock, due);
      continue;
    }
    // Due: cancel the call (the client sees CANCELLED); its ticket, still alive as
    // the call has not returned yet, removes it from watched_ when it does.
    const uint64_t id = schedule_.begin()->second;
    schedule_.erase(schedule_.begin());
    auto it = watched_.find(id);
    if (it != watched_.end()) it->second->TryCancel();
  }
}

}  // namespace silhouette
