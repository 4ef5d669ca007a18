#pragma once
// One name <-> value table per enum, next to the enum. An enum E of tvcbf
// declares, in its own header and namespace,
//
//   inline constexpr EnumNames<E, N> kENames{{{E::kA, "a"}, {E::kB, "b"}}};
//   constexpr const auto& NamesOf(E) { return kENames; }
//
// and every reader and writer of names (the io module's files, the tool, the
// Python bindings, the status strings of logs) goes through these tables:
// EnumName(E::kA) == "a", EnumFromName<E>("b") == E::kB. The order of a
// table is the order in which messages list the names.

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace tvcbf {

template <class E>
struct EnumEntry {
  E value;
  std::string_view name;
};

template <class E, std::size_t N>
using EnumNames = std::array<EnumEntry<E>, N>;

/// The name of `value` ("unknown" for a value not in the table).
template <class E>
constexpr std::string_view EnumName(E value) {
  for (const auto& e : NamesOf(value)) {
    if (e.value == value) return e.name;
  }
  return "unknown";
}

/// The value named `name`, if any.
template <class E>
constexpr std::optional<E> EnumFromName(std::string_view name) {
  for (const auto& e : NamesOf(E{})) {
    if (e.name == name) return e.value;
  }
  return std::nullopt;
}

/// The names, in table order, joined by `separator`, each between `quote`s.
template <class E>
std::string EnumNameList(std::string_view separator = ", ", std::string_view quote = "") {
  std::string s;
  for (const auto& e : NamesOf(E{})) {
    if (!s.empty()) s += separator;
    s.append(quote).append(e.name).append(quote);
  }
  return s;
}

}  // namespace tvcbf
