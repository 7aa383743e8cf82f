// client.cpp — gpt::dds::Client (gptctl, gpt-record, tests).
#include "gpt/dds/client.hpp"

#include <unistd.h>

#include <chrono>
#include <cstring>
#include <iterator>
#include <random>
#include <thread>

#include "gpt/core/types.hpp"
#include "gpt/dds/names.hpp"

namespace gpt::dds {

namespace {
using Clock = std::chrono::steady_clock;
Clock::time_point deadline_after(double s) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}
dds_duration_t remaining(Clock::time_point d) {
  const auto left = d - Clock::now();
  if (left <= Clock::duration::zero()) return 0;
  return std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
}
}  // namespace

std::string make_sender_id(const std::string& program) {
  char host[64] = "host";
  (void)gethostname(host, sizeof host - 1);
  host[sizeof host - 1] = '\0';
  std::random_device rd;
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.12s:%.16s:%d:%08x", program.c_str(), host, static_cast<int>(getpid()), rd());
  return std::string(buf).substr(0, 48);
}

Client::Client(std::uint32_t domain, unsigned topics, std::string sender, const dds_qos_t* participant_qos)
    : sender_(std::move(sender)) {
  if (sender_.size() > 48) sender_.resize(48);
  participant_ = Entity(check(dds_create_participant(domain, participant_qos, nullptr), "dds_create_participant"));
  const dds_entity_t pp = participant_;
  waitset_ = check(dds_create_waitset(pp), "dds_create_waitset");
  auto attach = [&](dds_entity_t reader) {
    const dds_entity_t rc = check(dds_create_readcondition(reader, DDS_ANY_STATE), "dds_create_readcondition");
    check(dds_waitset_attach(waitset_, rc, reader), "dds_waitset_attach");
  };
  if (topics & kClientTelemetry) {
    tel_reader_ = create_reader(pp, create_topic(pp, TopicId::kTelemetry), TopicId::kTelemetry);
    attach(tel_reader_);
  }
  if (topics & kClientEvents) {
    ev_reader_ = create_reader(pp, create_topic(pp, TopicId::kEvents), TopicId::kEvents);
    attach(ev_reader_);
  }
  if (topics & kClientStatus) {
    st_reader_ = create_reader(pp, create_topic(pp, TopicId::kStatus), TopicId::kStatus);
    attach(st_reader_);
  }
  if (topics & kClientCommands) {
    cmd_writer_ = create_writer(pp, create_topic(pp, TopicId::kCommands), TopicId::kCommands);
    stop_writer_ = create_writer(pp, create_topic(pp, TopicId::kStop), TopicId::kStop);
  }
}

Client::~Client() = default;

bool Client::wait_any(double timeout_s) {
  const dds_return_t n = dds_waitset_wait(waitset_, nullptr, 0, remaining(deadline_after(timeout_s)));
  return n > 0;
}

bool Client::wait_status(double timeout_s, gpt_dds_Status& out) {
  if (st_reader_ == 0) return false;
  const auto deadline = deadline_after(timeout_s);
  for (;;) {
    gpt_dds_Status s;
    void* p = &s;
    dds_sample_info_t info;
    const dds_return_t n = dds_read(st_reader_, &p, &info, 1, 1);
    if (n > 0 && info.valid_data && info.instance_state == DDS_IST_ALIVE) {
      out = s;
      return true;
    }
    const dds_duration_t left = remaining(deadline);
    if (left <= 0) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

bool Client::wait_command_reader(double timeout_s) {
  if (cmd_writer_ == 0) return false;
  const auto deadline = deadline_after(timeout_s);
  auto matched = [](dds_entity_t w) {
    dds_publication_matched_status_t st;
    return dds_get_publication_matched_status(w, &st) == DDS_RETCODE_OK && st.current_count > 0;
  };
  for (;;) {
    if (matched(cmd_writer_) && matched(stop_writer_)) return true;
    if (remaining(deadline) <= 0) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::uint32_t Client::send(gpt_dds_Command c) {
  set_string(c.sender, sender_);
  c.seq = next_seq_++;
  return send_raw(c) ? c.seq : 0;
}

bool Client::send_raw(const gpt_dds_Command& c) {
  const bool stop = c.kind == static_cast<std::uint8_t>(core::CommandKind::kStop) ||
                    c.kind == static_cast<std::uint8_t>(core::CommandKind::kManualReelStop);
  return send_on(c, !stop);
}

bool Client::send_on(const gpt_dds_Command& c, bool commands_topic) {
  const dds_entity_t w = commands_topic ? cmd_writer_ : stop_writer_;
  return w != 0 && dds_write(w, &c) >= 0;
}

void Client::pull_events() {
  if (ev_reader_ == 0) return;
  const auto acc = static_cast<std::uint8_t>(EventKind::kCommandAccepted);
  const auto rej = static_cast<std::uint8_t>(EventKind::kCommandRejected);
  constexpr int kBatch = 32;
  static thread_local gpt_dds_Event buf[kBatch];
  void* ptrs[kBatch];
  dds_sample_info_t info[kBatch];
  for (int i = 0; i < kBatch; ++i) ptrs[i] = &buf[i];
  for (;;) {
    const dds_return_t n = dds_take(ev_reader_, ptrs, info, kBatch, kBatch);
    if (n <= 0) break;
    for (dds_return_t i = 0; i < n; ++i)
      if (info[i].valid_data) {
        backlog_.push_back(buf[i]);
        if ((buf[i].kind == acc || buf[i].kind == rej) &&
            std::strncmp(buf[i].sender, sender_.c_str(), sizeof buf[i].sender) == 0)
          own_acks_.emplace(buf[i].seq, std::prev(backlog_.end()));
      }
    // Bounded: a console that never takes its events keeps the newest.
    while (backlog_.size() > kMaxBacklog) {
      const auto front = backlog_.begin();
      const auto range = own_acks_.equal_range(front->seq);
      for (auto it = range.first; it != range.second; ++it)
        if (it->second == front) {
          own_acks_.erase(it);
          break;
        }
      backlog_.pop_front();
    }
  }
}

bool Client::wait_ack(std::uint32_t seq, double timeout_s, gpt_dds_Event& out) {
  const auto deadline = deadline_after(timeout_s);
  for (;;) {
    pull_events();
    // Our own acknowledgements are indexed as they arrive, so a flood of
    // other consoles' events never makes this look slower.
    const auto hit = own_acks_.find(seq);
    if (hit != own_acks_.end()) {
      out = *hit->second;
      backlog_.erase(hit->second);
      own_acks_.erase(hit);
      return true;
    }
    const dds_duration_t left = remaining(deadline);
    if (left <= 0) return false;
    (void)dds_waitset_wait(waitset_, nullptr, 0, left < DDS_MSECS(20) ? left : DDS_MSECS(20));
  }
}

std::vector<gpt_dds_Event> Client::take_events(double timeout_s) {
  const auto deadline = deadline_after(timeout_s);
  pull_events();
  while (backlog_.empty()) {
    const dds_duration_t left = remaining(deadline);
    if (left <= 0) break;
    (void)dds_waitset_wait(waitset_, nullptr, 0, left < DDS_MSECS(20) ? left : DDS_MSECS(20));
    pull_events();
  }
  std::vector<gpt_dds_Event> v(backlog_.begin(), backlog_.end());
  backlog_.clear();
  own_acks_.clear();
  return v;
}

std::vector<gpt_dds_Telemetry> Client::take_telemetry(std::size_t max, double timeout_s) {
  std::vector<gpt_dds_Telemetry> v;
  if (tel_reader_ == 0 || max == 0) return v;
  const auto deadline = deadline_after(timeout_s);
  constexpr int kBatch = 64;
  std::vector<gpt_dds_Telemetry> buf(kBatch);
  void* ptrs[kBatch];
  dds_sample_info_t info[kBatch];
  for (int i = 0; i < kBatch; ++i) ptrs[i] = &buf[static_cast<std::size_t>(i)];
  for (;;) {
    while (v.size() < max) {
      const int want = static_cast<int>(std::min<std::size_t>(kBatch, max - v.size()));
      const dds_return_t n = dds_take(tel_reader_, ptrs, info, static_cast<std::size_t>(want), static_cast<std::uint32_t>(want));
      if (n <= 0) break;
      for (dds_return_t i = 0; i < n; ++i)
        if (info[i].valid_data) v.push_back(buf[static_cast<std::size_t>(i)]);
    }
    if (!v.empty()) return v;
    const dds_duration_t left = remaining(deadline);
    if (left <= 0) return v;
    (void)dds_waitset_wait(waitset_, nullptr, 0, left < DDS_MSECS(20) ? left : DDS_MSECS(20));
  }
}

}  // namespace gpt::dds
