#include "quadtrack/mocap/vrpn_names.hpp"

#include <algorithm>

#include "quadtrack/mocap/vrpn_tracker.hpp"

namespace quadtrack::mocap::vrpn {

TypeKind classify_type(std::string_view name) {
  if (name == kPosQuatType) return TypeKind::kPosQuat;
  if (name == kVelocityType) return TypeKind::kVelocity;
  if (name == kAccelerationType) return TypeKind::kAcceleration;
  if (name == kPingType) return TypeKind::kPing;
  if (name == kPongType) return TypeKind::kPong;
  return TypeKind::kOther;
}

NameTable::NameTable(std::int32_t capacity)
    : entries_(static_cast<std::size_t>(std::max<std::int32_t>(capacity, 1))) {}

Error NameTable::set(std::int32_t id, std::string_view name) {
  if (id < 0 || id >= capacity()) return Error::kIdOutOfRange;
  if (name.empty() || name.size() > sizeof(Entry::text) ||
      name.find('\0') != std::string_view::npos)
    return Error::kBadDescription;
  Entry& entry = entries_[static_cast<std::size_t>(id)];
  if (!entry.known) ++size_;
  entry.known = true;
  entry.kind = classify_type(name);
  entry.length = static_cast<std::uint8_t>(name.size());
  std::copy(name.begin(), name.end(), entry.text);
  end_id_ = std::max(end_id_, id + 1);
  return Error::kNone;
}

std::optional<std::int32_t> NameTable::add(std::string_view name) {
  if (const auto existing = find(name)) return existing;
  if (end_id_ >= capacity()) return std::nullopt;
  const std::int32_t id = end_id_;
  if (set(id, name) != Error::kNone) return std::nullopt;
  return id;
}

bool NameTable::known(std::int32_t id) const {
  return id >= 0 && id < capacity() && entries_[static_cast<std::size_t>(id)].known;
}

std::optional<std::string_view> NameTable::name(std::int32_t id) const {
  if (!known(id)) return std::nullopt;
  const Entry& entry = entries_[static_cast<std::size_t>(id)];
  return std::string_view(entry.text, entry.length);
}

TypeKind NameTable::kind(std::int32_t id) const {
  return known(id) ? entries_[static_cast<std::size_t>(id)].kind : TypeKind::kOther;
}

std::optional<std::int32_t> NameTable::find(std::string_view name) const {
  for (std::int32_t id = 0; id < end_id_; ++id) {
    const Entry& entry = entries_[static_cast<std::size_t>(id)];
    if (entry.known && std::string_view(entry.text, entry.length) == name) return id;
  }
  return std::nullopt;
}

void NameTable::clear() {
  for (auto& entry : entries_) entry.known = false;
  end_id_ = 0;
  size_ = 0;
}

}  // namespace quadtrack::mocap::vrpn
