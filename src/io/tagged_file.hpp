// The binary frame that checkpoint.bin and prepared packings share: a magic, a format version,
// the dimension, the format's own header words, a payload of tagged fields and a checksum.
//
// Layout (native byte order, which is little-endian on every supported machine):
//   offset  0  magic (8 bytes)
//           8  u32 format version
//          12  u32 dimension (2 or 3)
//          16  the format's header words, u64 each (checkpoint: config hash, step; packing: none)
//       H - 8  u64 payload length P (H = FileFormat::header_bytes)
//           H  payload (P bytes): fields in the order of the format's visit function, each as
//              u32 tag (FNV-1a 32 of its name, xor its type code), then an 8-byte scalar or a
//              u64 element count followed by the elements
//       H + P  u64 checksum: FNV-1a 64 of all preceding bytes
// One templated visit function reads and writes a payload (FieldWriter, FieldReader), so the two
// directions cannot drift apart; a field read as another name or type is caught by its tag. The
// reader never allocates more than the file's length. Every problem throws the format's Error
// with one line naming the file.
#pragma once

#include <fmt/format.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "io/durable_file.hpp"

namespace granrheo::io {

static_assert(std::endian::native == std::endian::little,
              "binary files are written in little-endian byte order");

struct FileFormat {
  std::string_view magic;  // 8 bytes
  std::uint32_t version = 0;
  std::size_t header_bytes = 0;  // magic, version, dimension, header words, payload length
  std::string_view what;         // "granrheo checkpoint", for messages
};

namespace tagged {

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {
  using Element = T;
};

// Type codes in the field tags: a field read as another type is caught by its tag.
template <class T>
constexpr std::uint32_t type_code() {
  if constexpr (IsVector<T>::value) {
    return 0x100u | type_code<typename IsVector<T>::Element>();
  } else if constexpr (std::is_same_v<T, bool>) {
    return 1;
  } else if constexpr (std::is_floating_point_v<T>) {
    return 0x10u | static_cast<std::uint32_t>(sizeof(T));
  } else if constexpr (std::is_signed_v<T>) {
    return 0x20u | static_cast<std::uint32_t>(sizeof(T));
  } else {
    return 0x30u | static_cast<std::uint32_t>(sizeof(T));
  }
}

template <class T>
std::uint32_t field_tag(std::string_view name) {
  std::uint32_t hash = 2166136261u;  // FNV-1a 32
  for (const char c : name) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 16777619u;
  }
  return hash ^ (type_code<T>() << 20);
}

template <class T>
void append_raw(std::string& out, const T& value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

template <class T>
T read_at(std::string_view bytes, std::size_t offset) {
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

}  // namespace tagged

// Appends each field to a byte string.
class FieldWriter {
 public:
  explicit FieldWriter(std::string& out) : out_(out) {}

  template <class T>
  void operator()(std::string_view name, T& field) {
    tagged::append_raw(out_, tagged::field_tag<T>(name));
    if constexpr (tagged::IsVector<T>::value) {
      using Element = typename tagged::IsVector<T>::Element;
      tagged::append_raw(out_, static_cast<std::uint64_t>(field.size()));
      if (!field.empty()) {
        out_.append(reinterpret_cast<const char*>(field.data()), field.size() * sizeof(Element));
      }
    } else if constexpr (std::is_same_v<T, bool>) {
      tagged::append_raw(out_, static_cast<std::uint64_t>(field ? 1 : 0));
    } else {
      static_assert(sizeof(T) == 8, "scalars are 8 bytes");
      tagged::append_raw(out_, field);
    }
  }

 private:
  std::string& out_;
};

// Reads the fields back, checking every tag and length against the bytes that are left.
template <class Error>
class FieldReader {
 public:
  FieldReader(std::string_view payload, const std::string& name) : payload_(payload), name_(name) {}

  template <class T>
  void operator()(std::string_view name, T& field) {
    const auto tag = take<std::uint32_t>(name);
    if (tag != tagged::field_tag<T>(name)) {
      fail(
          fmt::format("field '{}' expected at payload byte {}, another field found there: the "
                      "file has another layout (written by another granrheo version?)",
                      name, position_ - sizeof(tag)));
    }
    if constexpr (tagged::IsVector<T>::value) {
      using Element = typename tagged::IsVector<T>::Element;
      const auto count = take<std::uint64_t>(name);
      const std::size_t left = payload_.size() - position_;
      if (count > left / sizeof(Element)) {
        fail(
            fmt::format("field '{}' claims {} elements, but only {} bytes are left: truncated or "
                        "corrupted",
                        name, count, left));
      }
      field.resize(static_cast<std::size_t>(count));
      // An empty vector's data() may be null, which memcpy does not accept even for 0 bytes.
      if (!field.empty()) {
        std::memcpy(field.data(), payload_.data() + position_, field.size() * sizeof(Element));
      }
      position_ += field.size() * sizeof(Element);
    } else if constexpr (std::is_same_v<T, bool>) {
      const auto value = take<std::uint64_t>(name);
      if (value > 1) fail(fmt::format("field '{}' holds {}, not a truth value", name, value));
      field = value == 1;
    } else {
      field = take<T>(name);
    }
  }

  std::size_t left() const { return payload_.size() - position_; }

  // Throws unless every byte of the payload was read.
  void finish() const {
    if (left() != 0) fail(fmt::format("{} bytes after the last field: another layout", left()));
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw Error(fmt::format("{}: {}", name_, what));
  }

 private:
  template <class T>
  T take(std::string_view field) {
    if (payload_.size() - position_ < sizeof(T)) {
      fail(fmt::format("truncated in field '{}' (payload byte {} of {})", field, position_,
                       payload_.size()));
    }
    T value;
    std::memcpy(&value, payload_.data() + position_, sizeof(T));
    position_ += sizeof(T);
    return value;
  }

  std::string_view payload_;
  std::size_t position_ = 0;
  const std::string& name_;
};

// The header of a new file, its payload length still 0 (finish_file fills it in).
inline std::string begin_file(const FileFormat& format, std::uint32_t dimension,
                              std::initializer_list<std::uint64_t> words) {
  std::string bytes(format.magic);
  tagged::append_raw(bytes, format.version);
  tagged::append_raw(bytes, dimension);
  for (const std::uint64_t word : words) tagged::append_raw(bytes, word);
  tagged::append_raw(bytes, std::uint64_t{0});
  return bytes;
}

// Fills in the payload length and appends the checksum.
inline void finish_file(const FileFormat& format, std::string& bytes) {
  const auto payload_bytes = static_cast<std::uint64_t>(bytes.size() - format.header_bytes);
  std::memcpy(bytes.data() + format.header_bytes - 8, &payload_bytes, sizeof(payload_bytes));
  tagged::append_raw(bytes, fnv1a(bytes));
}

// Whether `bytes` begin with the format's magic.
inline bool has_magic(const FileFormat& format, std::string_view bytes) {
  return bytes.substr(0, format.magic.size()) == format.magic;
}

// Checks the frame (magic, header, version, length, checksum, dimension 2 or 3); `name` names
// the file in messages.
template <class Error>
void check_file(const FileFormat& format, std::string_view bytes, const std::string& name) {
  auto fail = [&](const std::string& what) { throw Error(fmt::format("{}: {}", name, what)); };
  if (bytes.size() < format.magic.size() || !has_magic(format, bytes)) {
    fail(fmt::format("not a {} (no {} magic)", format.what, format.magic));
  }
  if (bytes.size() < format.header_bytes + 8) {
    fail(fmt::format("truncated: {} bytes, shorter than the header", bytes.size()));
  }
  const auto version = tagged::read_at<std::uint32_t>(bytes, 8);
  if (version != format.version) {
    fail(fmt::format("format version {}, this granrheo reads version {}", version, format.version));
  }
  const auto payload_bytes = tagged::read_at<std::uint64_t>(bytes, format.header_bytes - 8);
  const std::uint64_t expected = format.header_bytes + 8;
  if (payload_bytes > bytes.size() || payload_bytes + expected != bytes.size()) {
    fail(fmt::format("truncated or padded: {} bytes, the header announces {}", bytes.size(),
                     payload_bytes <= bytes.size()
                         ? fmt::format("{}", payload_bytes + expected)
                         : fmt::format("a payload of {}", payload_bytes)));
  }
  if (tagged::read_at<std::uint64_t>(bytes, bytes.size() - 8) !=
      fnv1a(bytes.substr(0, bytes.size() - 8))) {
    fail("corrupted: the checksum does not match the contents");
  }
  const auto dimension = tagged::read_at<std::uint32_t>(bytes, 12);
  if (dimension != 2 && dimension != 3) {
    fail(fmt::format("dimension {} is neither 2 nor 3", dimension));
  }
}

inline std::uint32_t file_dimension(std::string_view bytes) {
  return tagged::read_at<std::uint32_t>(bytes, 12);
}

// Header word k (0, 1, ...) of a checked file.
inline std::uint64_t file_word(std::string_view bytes, std::size_t k) {
  return tagged::read_at<std::uint64_t>(bytes, 16 + 8 * k);
}

// The payload of a checked file.
inline std::string_view file_payload(const FileFormat& format, std::string_view bytes) {
  return bytes.substr(format.header_bytes, bytes.size() - format.header_bytes - 8);
}

}  // namespace granrheo::io
