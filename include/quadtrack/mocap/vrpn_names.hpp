// Id <-> name tables (docs/protocols/vrpn.md §7). Each side numbers its own senders and
// types 0, 1, 2... in registration order; a receiver keeps, per link, the
// peer's sender table and type table, filled from the peer's descriptions,
// which may arrive at any time. Fixed capacity, allocated at construction:
// a description never allocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "quadtrack/mocap/vrpn_error.hpp"
#include "quadtrack/mocap/vrpn_system.hpp"

namespace quadtrack::mocap::vrpn {

// What a type name means to this codec; resolved once per description so
// that decoding a report needs no string compare.
enum class TypeKind : std::uint8_t { kOther, kPosQuat, kVelocity, kAcceleration, kPing, kPong };

TypeKind classify_type(std::string_view name);

class NameTable {
 public:
  static constexpr std::int32_t kDefaultCapacity = 512;

  explicit NameTable(std::int32_t capacity = kDefaultCapacity);

  // Peer side: defines (or redefines) `id`. kIdOutOfRange if id < 0 or
  // >= capacity; kBadDescription if the name is empty or longer than 99 bytes.
  Error set(std::int32_t id, std::string_view name);
  // Own side: the id of `name`, registering it as the next id if new;
  // nullopt if the table is full or the name is not acceptable.
  std::optional<std::int32_t> add(std::string_view name);

  bool known(std::int32_t id) const;
  // The name of `id`, or nullopt if not described. The view stays valid
  // until `id` is set again or the table is cleared.
  std::optional<std::string_view> name(std::int32_t id) const;
  TypeKind kind(std::int32_t id) const;                           // kOther for unknown ids
  std::optional<std::int32_t> find(std::string_view name) const;  // lowest id with this name

  // Highest described id + 1 (ids are normally dense from 0).
  std::int32_t end_id() const { return end_id_; }
  std::size_t size() const { return size_; }  // number of described ids
  std::int32_t capacity() const { return static_cast<std::int32_t>(entries_.size()); }
  void clear();

 private:
  struct Entry {
    bool known = false;
    TypeKind kind = TypeKind::kOther;
    std::uint8_t length = 0;
    char text[kMaxNameSize - 1] = {};
  };
  std::vector<Entry> entries_;
  std::int32_t end_id_ = 0;
  std::size_t size_ = 0;
};

}  // namespace quadtrack::mocap::vrpn
