// The number of members of an aggregate, counted by the compiler (the field-table tests: a member
// added to an options struct fails them until it has a row or a hand-written entry).
#pragma once

#include <cstddef>
#include <utility>

namespace motortune::test_support {

// The number of members of an aggregate: the largest N for which T{x1, …, xN} compiles with xi
// convertible to anything (no brace elision: every member takes one initializer).
struct AnyMember {
  template <class T>
  operator T() const;  // only in unevaluated contexts
};
template <std::size_t>
using Any = AnyMember;
template <class T, std::size_t N>
constexpr bool initializable() {
  return []<std::size_t... I>(std::index_sequence<I...>) { return requires { T{Any<I>{}...}; }; }(
      std::make_index_sequence<N>{});
}
template <class T, std::size_t N = 0>
constexpr std::size_t member_count() {
  if constexpr (initializable<T, N + 1>())
    return member_count<T, N + 1>();
  else
    return N;
}


}  // namespace motortune::test_support
