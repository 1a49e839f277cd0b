#include "tools/tensorboard.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "common/archive.hpp"

namespace safehands::tools {

namespace {
// protobuf wire format: varints, and (field << 3 | wire type) keys
void varint(std::vector<std::uint8_t>& out, std::uint64_t v) {
  while (v >= 0x80) {
    out.push_back(std::uint8_t(v | 0x80));
    v >>= 7;
  }
  out.push_back(std::uint8_t(v));
}
void key(std::vector<std::uint8_t>& out, int field, int wire) { varint(out, std::uint64_t(field) << 3 | wire); }
// (resize and copy rather than insert: GCC 12 warns falsely on inserting a range into a vector)
void append(std::vector<std::uint8_t>& out, const void* data, size_t n) {
  if (n == 0) return;
  const size_t old = out.size();
  out.resize(old + n);
  std::memcpy(out.data() + old, data, n);
}
template <class T>
void fixed(std::vector<std::uint8_t>& out, T v) { append(out, &v, sizeof(T)); }
void bytes_field(std::vector<std::uint8_t>& out, int field, const void* data, size_t n) {
  key(out, field, 2);
  varint(out, n);
  append(out, data, n);
}
// an Event's wall_time and step, the fields every event starts with
std::vector<std::uint8_t> event_header(double wall_time, std::int64_t step) {
  std::vector<std::uint8_t> event;
  key(event, 1, 1);  // double, fixed 64
  fixed(event, wall_time);
  key(event, 2, 0);
  varint(event, std::uint64_t(step));
  return event;
}
double now_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}
}  // namespace

std::uint32_t masked_crc32c(const void* data, size_t n) {
  const std::uint32_t crc = crc32c(data, n);
  return ((crc >> 15) | (crc << 17)) + 0xa282ead8u;
}

std::vector<std::uint8_t> tfrecord(const std::vector<std::uint8_t>& data) {
  std::vector<std::uint8_t> out;
  const std::uint64_t length = data.size();
  fixed(out, length);
  fixed(out, masked_crc32c(&length, sizeof(length)));
  append(out, data.data(), data.size());
  fixed(out, masked_crc32c(data.data(), data.size()));
  return out;
}

std::vector<std::uint8_t> scalar_event(double wall_time, std::int64_t step,
                                       const std::vector<std::pair<std::string, float>>& values) {
  std::vector<std::uint8_t> summary;
  for (const auto& [tag, v] : values) {
    std::vector<std::uint8_t> value;
    bytes_field(value, 1, tag.data(), tag.size());
    key(value, 2, 5);  // float, fixed 32
    fixed(value, v);
    bytes_field(summary, 1, value.data(), value.size());
  }
  std::vector<std::uint8_t> event = event_header(wall_time, step);
  bytes_field(event, 5, summary.data(), summary.size());
  return event;
}

std::vector<std::uint8_t> session_start_event(double wall_time, std::int64_t step) {
  std::vector<std::uint8_t> session_log;
  key(session_log, 1, 0);
  varint(session_log, 1);  // START
  std::vector<std::uint8_t> event = event_header(wall_time, step);
  bytes_field(event, 7, session_log.data(), session_log.size());
  return event;
}

EventWriter::EventWriter(const std::string& dir, std::int64_t purge_from) {
  const std::string prefix = "events.out.tfevents.";
  long seconds = long(now_seconds());
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0) seconds = std::max(seconds, std::atol(name.c_str() + prefix.size()) + 1);
  }
  path_ = dir + "/" + prefix + std::to_string(seconds) + ".safehands";
  file_ = std::fopen(path_.c_str(), "wbx");  // x: fails if the file exists, so two writers never share one
  if (!file_) throw std::runtime_error(path_ + ": cannot create the TensorBoard event file");
  std::vector<std::uint8_t> first;
  key(first, 1, 1);
  fixed(first, now_seconds());
  const char version[] = "brain.Event:2";
  bytes_field(first, 3, version, sizeof(version) - 1);
  write(first);
  if (purge_from >= 0) write(session_start_event(now_seconds(), purge_from));
}

EventWriter::~EventWriter() {
  if (file_) std::fclose(file_);
}

void EventWriter::scalars(std::int64_t step, const std::vector<std::pair<std::string, float>>& values) {
  write(scalar_event(now_seconds(), step, values));
}

void EventWriter::write(const std::vector<std::uint8_t>& event) {
  const std::vector<std::uint8_t> record = tfrecord(event);
  if (std::fwrite(record.data(), 1, record.size(), file_) != record.size() || std::fflush(file_) != 0)
    throw std::runtime_error(path_ + ": writing a TensorBoard record failed");
}

}  // namespace safehands::tools
