#include "tools/npz.hpp"

#include <array>
#include <cstring>

#include "common/archive.hpp"

namespace safehands::tools {

namespace {
// CRC-32 (ISO 3309, zip's), not the CRC32C of our checkpoints
std::uint32_t crc32(const std::uint8_t* p, size_t n) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void put16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(v & 0xFF), out.push_back(v >> 8);
}
void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) out.push_back((v >> (8 * k)) & 0xFF);
}
}  // namespace

void NpzWriter::add_npy(const std::string& name, const std::string& descr, const std::vector<long>& shape,
                        const void* data, size_t bytes) {
  // .npy version 1.0: magic, version, header length, a dict padded so the data start at a
  // multiple of 64
  std::string dims;
  for (long d : shape) dims += std::to_string(d) + ",";
  if (shape.size() > 1) dims.pop_back();
  std::string header = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': (" + dims + "), }";
  const size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header += '\n';
  Entry e;
  e.name = name + ".npy";
  const char magic[] = "\x93NUMPY";
  e.bytes.insert(e.bytes.end(), magic, magic + 6);
  e.bytes.push_back(1), e.bytes.push_back(0);
  put16(e.bytes, static_cast<std::uint16_t>(header.size()));
  e.bytes.insert(e.bytes.end(), header.begin(), header.end());
  const auto* p = static_cast<const std::uint8_t*>(data);
  e.bytes.insert(e.bytes.end(), p, p + bytes);
  entries_.push_back(std::move(e));
}

void NpzWriter::add(const std::string& name, const std::vector<long>& shape, const float* data) {
  long n = 1;
  for (long d : shape) n *= d;
  add_npy(name, "<f4", shape, data, size_t(n) * sizeof(float));
}
void NpzWriter::add(const std::string& name, const std::vector<long>& shape, const std::int32_t* data) {
  long n = 1;
  for (long d : shape) n *= d;
  add_npy(name, "<i4", shape, data, size_t(n) * sizeof(std::int32_t));
}
void NpzWriter::add_text(const std::string& name, const std::string& text) {
  add_npy(name, "|u1", {long(text.size())}, text.data(), text.size());
}

void NpzWriter::write(const std::string& path) const {
  // a zip archive, every member stored: local headers and data, then the central directory
  std::vector<std::uint8_t> out, central;
  for (const Entry& e : entries_) {
    const std::uint32_t crc = crc32(e.bytes.data(), e.bytes.size()), size = std::uint32_t(e.bytes.size());
    const std::uint32_t offset = std::uint32_t(out.size());
    put32(out, 0x04034b50), put16(out, 20), put16(out, 0), put16(out, 0), put16(out, 0), put16(out, 0x21);
    put32(out, crc), put32(out, size), put32(out, size), put16(out, std::uint16_t(e.name.size())), put16(out, 0);
    out.insert(out.end(), e.name.begin(), e.name.end());
    out.insert(out.end(), e.bytes.begin(), e.bytes.end());
    put32(central, 0x02014b50), put16(central, 20), put16(central, 20), put16(central, 0), put16(central, 0);
    put16(central, 0), put16(central, 0x21), put32(central, crc), put32(central, size), put32(central, size);
    put16(central, std::uint16_t(e.name.size())), put16(central, 0), put16(central, 0), put16(central, 0);
    put16(central, 0), put32(central, 0), put32(central, offset);
    central.insert(central.end(), e.name.begin(), e.name.end());
  }
  const std::uint32_t central_offset = std::uint32_t(out.size()), central_size = std::uint32_t(central.size());
  out.insert(out.end(), central.begin(), central.end());
  put32(out, 0x06054b50), put16(out, 0), put16(out, 0), put16(out, std::uint16_t(entries_.size()));
  put16(out, std::uint16_t(entries_.size())), put32(out, central_size), put32(out, central_offset), put16(out, 0);
  write_file_atomically(path, out.data(), out.size());
}

}  // namespace safehands::tools
