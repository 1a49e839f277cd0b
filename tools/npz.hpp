// Writing NumPy .npz files (a zip of .npy arrays, stored without compression), so exported
// policies and dumps open with numpy.load and nothing else. Little-endian float32, int32 or
// uint8 arrays of any shape.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace safehands::tools {

class NpzWriter {
 public:
  void add(const std::string& name, const std::vector<long>& shape, const float* data);
  void add(const std::string& name, const std::vector<long>& shape, const std::int32_t* data);
  void add_text(const std::string& name, const std::string& text);  // a uint8 array of the bytes
  // Writes the archive atomically; throws std::runtime_error naming the file on failure.
  void write(const std::string& path) const;

 private:
  void add_npy(const std::string& name, const std::string& descr, const std::vector<long>& shape, const void* data,
               size_t bytes);
  struct Entry {
    std::string name;
    std::vector<std::uint8_t> bytes;  // the .npy file
  };
  std::vector<Entry> entries_;
};

}  // namespace safehands::tools
