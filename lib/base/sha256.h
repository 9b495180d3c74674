#pragma once
// SHA-256 (FIPS 180-4) for the input hashes in render's manifest.json and the output layer's
// record of what it wrote. Written here rather than taken from OpenSSL: no library EdgeP4
// already depends on offers it, and hashing its own files does not justify a new link
// dependency. A 16x16 pose table makes that tens of megabytes per render, so on x86-64 the
// CPU's SHA instructions are used where present.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace edgep4 {

class Sha256 {
 public:
  // `fastest` uses the CPU's SHA instructions where it has them (x86-64 SHA extensions);
  // `portable` never does (tests compare the two).
  enum class Implementation { fastest, portable };
  explicit Sha256(Implementation implementation = Implementation::fastest);
  void update(std::span<const std::uint8_t> bytes);
  void update(std::string_view text);
  std::array<std::uint8_t, 32> finish();  // the object must not be updated afterwards
  std::string finish_hex();               // finish() in lower-case hex
  bool accelerated() const;               // the SHA instructions are in use

 private:
  void block(const std::uint8_t* p);                     // portable, one 64-byte block
  void blocks(const std::uint8_t* p, std::size_t count);  // `count` blocks, fastest available
  std::array<std::uint32_t, 8> h_;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t length_ = 0;  // bytes
  bool accelerated_ = false;
};

std::string sha256_hex(std::string_view data);

}  // namespace edgep4
