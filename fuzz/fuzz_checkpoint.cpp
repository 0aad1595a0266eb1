// libFuzzer target: arbitrary bytes as a checkpoint file. The reader must only ever throw
// io::CheckpointError, and never allocate more than the input's length. Half the inputs get a
// valid checksum patched in, so that the fuzzer also reaches the payload reader behind it.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "io/checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace granrheo;
  std::string bytes(reinterpret_cast<const char*>(data), size);
  if (size >= io::kCheckpointHeaderBytes + 8 && (data[0] & 1) == 1) {
    bytes.replace(0, 8, "GRRHCKPT");
    const std::uint64_t payload = size - io::kCheckpointHeaderBytes - 8;
    std::memcpy(bytes.data() + 32, &payload, sizeof(payload));
    const std::uint64_t checksum = io::fnv1a(std::string_view(bytes).substr(0, size - 8));
    std::memcpy(bytes.data() + size - 8, &checksum, sizeof(checksum));
  }
  try {
    const io::CheckpointImage image = io::parse_checkpoint(std::move(bytes), "fuzz");
    io::SampleCheckpoint sample;
    if (image.header.dimension == 2) {
      Particles<2> particles;
      VerletList<2> list(1.0, 0.3);
      io::read_checkpoint<2>(image, sample, particles, list);
    } else {
      Particles<3> particles;
      VerletList<3> list(1.0, 0.3);
      io::read_checkpoint<3>(image, sample, particles, list);
    }
  } catch (const io::CheckpointError&) {
  }
  return 0;
}
