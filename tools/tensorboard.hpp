// TensorBoard event files, written without TensorFlow: each record is the TFRecord framing
//   uint64 length, uint32 masked CRC32C of the length bytes, the data, uint32 masked CRC32C of it
// (masked = ((crc >> 15) | (crc << 17)) + 0xa282ead8), around a hand-encoded protobuf Event:
//   Event { double wall_time = 1; int64 step = 2; string file_version = 3; Summary summary = 5;
//           SessionLog session_log = 7; }
//   Summary { repeated Value value = 1; }  Value { string tag = 1; float simple_value = 2; }
//   SessionLog { SessionStatus status = 1; }  (START = 1)
// The first record says file_version "brain.Event:2"; then one Event per scalars() call.
// A resumed run writes a new file whose second record is a SessionLog START at the first step it
// will log: TensorBoard then discards the records at that step and later that a run killed after
// its last checkpoint left in older files (its "purge orphaned data", as PyTorch's
// SummaryWriter(purge_step) writes it), so no step shows twice. TensorBoard reads a run's files
// in the order of their names, so each new file's <seconds> is later than every existing one's.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace safehands::tools {

std::uint32_t masked_crc32c(const void* data, size_t n);

// The bytes of one framed record (exposed for tests).
std::vector<std::uint8_t> tfrecord(const std::vector<std::uint8_t>& data);
// The protobuf bytes of an Event with scalar values.
std::vector<std::uint8_t> scalar_event(double wall_time, std::int64_t step,
                                       const std::vector<std::pair<std::string, float>>& values);
std::vector<std::uint8_t> session_start_event(double wall_time, std::int64_t step);

class EventWriter {
 public:
  // Creates DIR/events.out.tfevents.<seconds>.safehands (never an existing file). A resumed run
  // passes the first step it will log as purge_from: older files' records from there on are void.
  explicit EventWriter(const std::string& dir, std::int64_t purge_from = -1);
  ~EventWriter();
  EventWriter(const EventWriter&) = delete;
  EventWriter& operator=(const EventWriter&) = delete;
  void scalars(std::int64_t step, const std::vector<std::pair<std::string, float>>& values);
  const std::string& path() const { return path_; }

 private:
  void write(const std::vector<std::uint8_t>& event);
  std::FILE* file_ = nullptr;
  std::string path_;
};

}  // namespace safehands::tools
