// A minimal binary archive for checkpoints and env snapshots: values are appended as their
// native bytes (every supported machine is little-endian x86-64; the checkpoint header records
// the format version, not the byte order), arrays with their length first so that a reader
// can check it. ArchiveReader never reads past the end: a truncated or mismatched archive
// throws std::runtime_error naming what it was reading. Also CRC32C (Castagnoli), which the
// checkpoint files and the TensorBoard event writer share, and the atomic file write every
// record of a run goes through. Header-only; no dependencies beyond POSIX.
#pragma once

#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace safehands {

class ArchiveWriter {
 public:
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    raw(&v, sizeof(T));
  }
  template <class T>
  void array(const T* data, size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    value<std::uint64_t>(n);
    raw(data, n * sizeof(T));
  }
  template <class T>
  void vector(const std::vector<T>& v) { array(v.data(), v.size()); }
  void string(const std::string& s) { array(s.data(), s.size()); }
  void raw(const void* p, size_t n) {
    if (n == 0) return;
    const size_t old = bytes.size();
    bytes.resize(old + n);
    std::memcpy(bytes.data() + old, p, n);
  }
  std::vector<std::uint8_t> bytes;
};

class ArchiveReader {
 public:
  // `what` names the archive in errors ("checkpoint runs/x/latest.ckpt").
  ArchiveReader(std::span<const std::uint8_t> bytes, std::string what) : bytes_(bytes), what_(std::move(what)) {}

  template <class T>
  T value(const char* field) {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    raw(&v, sizeof(T), field);
    return v;
  }
  // Reads an array of exactly `n` elements into `out`; a different stored length is an error.
  template <class T>
  void array(T* out, size_t n, const char* field) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto stored = value<std::uint64_t>(field);
    if (stored != n)
      fail(std::string(field) + ": stored " + std::to_string(stored) + " elements, expected " + std::to_string(n));
    raw(out, n * sizeof(T), field);
  }
  // Reads into a vector that already has the expected size.
  template <class T>
  void vector(std::vector<T>& v, const char* field) { array(v.data(), v.size(), field); }
  // Reads a vector of any stored length (at most what is left).
  template <class T>
  std::vector<T> any_vector(const char* field) {
    const auto n = value<std::uint64_t>(field);
    if (n > remaining() / sizeof(T)) fail(std::string(field) + ": truncated");
    std::vector<T> v(n);
    raw(v.data(), n * sizeof(T), field);
    return v;
  }
  std::string string(const char* field) {
    const std::vector<char> c = any_vector<char>(field);
    return std::string(c.begin(), c.end());
  }
  void raw(void* out, size_t n, const char* field) {
    if (n > remaining()) fail(std::string(field) + ": truncated (" + std::to_string(remaining()) + " bytes left, " +
                              std::to_string(n) + " needed)");
    if (n == 0) return;  // an empty vector's data() may be null, which memcpy does not allow
    std::memcpy(out, bytes_.data() + pos_, n);
    pos_ += n;
  }
  size_t remaining() const { return bytes_.size() - pos_; }
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error(what_ + ": " + why + " (at byte " + std::to_string(pos_) + ")");
  }
  const std::string& what() const { return what_; }

 private:
  std::span<const std::uint8_t> bytes_;
  size_t pos_ = 0;
  std::string what_;
};

// CRC-32C (polynomial 0x1EDC6F41, reflected 0x82F63B78), continuing from `crc` (0 to start).
// crc32c("123456789") = 0xE3069283.
inline std::uint32_t crc32c(const void* data, size_t n, std::uint32_t crc = 0) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  const auto* p = static_cast<const std::uint8_t*>(data);
  crc = ~crc;
  for (size_t i = 0; i < n; ++i) crc = table[(crc ^ p[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

// Writes `n` bytes to `path` through `path`.tmp: written, flushed to disk, then renamed over
// `path`, so a crash leaves the old file or the new one, never part of one. Throws
// std::runtime_error naming the file and the step that failed; the temporary file is removed.
inline void write_file_atomically(const std::string& path, const void* data, size_t n) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot open " + tmp + " for writing: " + std::strerror(errno));
  const bool written = std::fwrite(data, 1, n, f) == n && std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
  if (std::fclose(f) != 0 || !written) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw std::runtime_error("writing " + tmp + " failed: " + why);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename " + tmp + " over " + path + ": " + why);
  }
}

inline void write_file_atomically(const std::string& path, const std::string& text) {
  write_file_atomically(path, text.data(), text.size());
}

// The bytes of a regular file of at most `max_bytes`: a device (/dev/zero), a FIFO or a
// directory would be read until memory runs out or forever. Throws std::runtime_error naming
// the file, what it was expected to be (`kind`, "a URDF file") and why it is refused.
inline std::string read_regular_file(const std::string& path, std::uintmax_t max_bytes, const std::string& kind) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw std::runtime_error(path + ": cannot open " + kind + ": no such file");
  if (!std::filesystem::is_regular_file(status))
    throw std::runtime_error(path + ": not a regular file (" + kind + " was expected)");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec || size > max_bytes)
    throw std::runtime_error(path + ": " + std::to_string(size) + " bytes, more than the " + std::to_string(max_bytes) +
                             " bytes " + kind + " may have");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error(path + ": cannot open it: " + std::strerror(errno));
  std::string bytes(size, '\0');
  const size_t got = std::fread(bytes.data(), 1, size, f);
  std::fclose(f);
  if (got != size) throw std::runtime_error(path + ": read " + std::to_string(got) + " of " + std::to_string(size) + " bytes");
  return bytes;
}

}  // namespace safehands
