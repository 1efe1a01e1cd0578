// A growable byte array for buffers that reach hundreds of megabytes a few bytes at a time (a level's delta
// planes): it grows by realloc, which glibc does for large blocks by remapping their pages rather than copying
// them, and it does not zero what the caller is about to write. Move-only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <span>
#include <utility>

namespace vxp {

class ByteBuffer {
 public:
  ByteBuffer() = default;
  ~ByteBuffer() { std::free(data_); }
  ByteBuffer(ByteBuffer&& other) noexcept
      : data_(std::exchange(other.data_, nullptr)),
        size_(std::exchange(other.size_, 0)),
        capacity_(std::exchange(other.capacity_, 0)) {}
  ByteBuffer& operator=(ByteBuffer&& other) noexcept {
    if (this != &other) {
      std::free(data_);
      data_ = std::exchange(other.data_, nullptr);
      size_ = std::exchange(other.size_, 0);
      capacity_ = std::exchange(other.capacity_, 0);
    }
    return *this;
  }
  ByteBuffer(const ByteBuffer&) = delete;
  ByteBuffer& operator=(const ByteBuffer&) = delete;

  // `n` more bytes, not initialized: the caller writes them. Throws std::bad_alloc.
  std::uint8_t* extend(std::size_t n) {
    if (size_ + n > capacity_) {
      std::size_t capacity = capacity_ ? capacity_ : 4096;
      while (capacity < size_ + n) capacity *= 2;
      void* grown = std::realloc(data_, capacity);
      if (!grown) throw std::bad_alloc();
      data_ = static_cast<std::uint8_t*>(grown);
      capacity_ = capacity;
    }
    std::uint8_t* at = data_ + size_;
    size_ += n;
    return at;
  }
  void push_back(std::uint8_t byte) { *extend(1) = byte; }
  // Drops the bytes from `size` on (size <= size()).
  void truncate(std::size_t size) { size_ = size < size_ ? size : size_; }

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  std::uint8_t* data() { return data_; }
  const std::uint8_t* data() const { return data_; }
  std::span<const std::uint8_t> span() const { return {data_, size_}; }
  std::uint8_t& back() { return data_[size_ - 1]; }

 private:
  std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0, capacity_ = 0;
};

}  // namespace vxp
