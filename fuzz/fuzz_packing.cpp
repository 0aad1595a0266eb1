// libFuzzer target: arbitrary bytes as a prepared packing (system.packing): granrheo's packing
// file or a LAMMPS data file, read as 2 and as 3 dimensions. The reader must only ever throw
// io::PackingError. Half the inputs that begin with the packing file's magic get a valid payload
// length and checksum patched in, so that the fuzzer also reaches the fields behind them.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "io/durable_file.hpp"
#include "io/packing_file.hpp"

namespace {

constexpr std::size_t kHeaderBytes = 24;  // magic, version, dimension, payload length

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace granrheo;
  std::string bytes(reinterpret_cast<const char*>(data), size);
  if (size >= kHeaderBytes + 8 && (data[0] & 1) == 1) {
    bytes.replace(0, 8, "GRRHPACK");
    const std::uint64_t payload = size - kHeaderBytes - 8;
    std::memcpy(bytes.data() + 16, &payload, sizeof(payload));
    const std::uint64_t checksum = io::fnv1a(std::string_view(bytes).substr(0, size - 8));
    std::memcpy(bytes.data() + size - 8, &checksum, sizeof(checksum));
  }
  try {
    io::parse_packing<2>(bytes, "fuzz");
  } catch (const io::PackingError&) {
  }
  try {
    io::parse_packing<3>(std::move(bytes), "fuzz");
  } catch (const io::PackingError&) {
  }
  return 0;
}
