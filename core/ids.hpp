#pragma once
// Strong id types: a BrickId cannot be passed where a DeviceId is expected.
#include <compare>
#include <cstddef>
#include <cstdint>
#include <functional>

namespace brickyard {

template <class Tag, class Rep = std::int32_t>
class StrongId {
 public:
  using rep_type = Rep;
  constexpr StrongId() = default;
  constexpr explicit StrongId(Rep value) : value_(value) {}
  [[nodiscard]] constexpr Rep value() const { return value_; }
  // Index into a vector that is keyed by this id.
  [[nodiscard]] constexpr std::size_t index() const { return static_cast<std::size_t>(value_); }
  constexpr auto operator<=>(const StrongId&) const = default;

 private:
  Rep value_{0};
};

using BrickId = StrongId<struct BrickIdTag>;
using DeviceId = StrongId<struct DeviceIdTag>;
using JobId = StrongId<struct JobIdTag>;
using FrameIndex = StrongId<struct FrameIndexTag>;

}  // namespace brickyard

template <class Tag, class Rep>
struct std::hash<brickyard::StrongId<Tag, Rep>> {
  std::size_t operator()(const brickyard::StrongId<Tag, Rep>& id) const noexcept {
    return std::hash<Rep>{}(id.value());
  }
};
