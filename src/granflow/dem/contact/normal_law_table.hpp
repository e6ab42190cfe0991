#pragma once
// The table of normal laws, one row per law: its index is the law's NormalModel value. The
// table drives the choices of dem.normal_model (names and their description), the dispatch of
// the force loops and of the wall normal force, the parameters each material pair holds
// (PairParamsOf) and which laws the lane loop serves (kLanes). A new normal law is its header
// (a ParamsOf<T>, make_params, eval on the number type T, kName, kLabel, kLanes; see
// normal_laws.hpp) and one row here; tests/dem/test_law_table.cpp checks the table against
// docs/config.md.
#include <cstddef>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "granflow/dem/contact/normal_laws.hpp"

namespace granflow::dem {

using NormalLaws = std::tuple<HertzNormal,  // 0: NormalModel::Hertz
                              LinearNormal  // 1: NormalModel::Linear
                              >;

inline constexpr std::size_t kNormalLawCount = std::tuple_size_v<NormalLaws>;

/// The row of law `Law` in the table.
template <class Law, std::size_t I = 0>
constexpr std::size_t normal_law_index() {
  static_assert(I < kNormalLawCount, "not a row of NormalLaws");
  if constexpr (std::is_same_v<std::tuple_element_t<I, NormalLaws>, Law>)
    return I;
  else
    return normal_law_index<Law, I + 1>();
}

/// A normal law by its row in the table; the enumerators name the rows for C++ callers.
enum class NormalModel : std::size_t {
  Hertz = normal_law_index<HertzNormal>(),
  Linear = normal_law_index<LinearNormal>(),
};

/// f.template operator()<Law>() for the law of row `model`.
template <std::size_t I = 0, class F>
GRANFLOW_DEM_INLINE decltype(auto) with_normal_law(NormalModel model, F&& f) {
  using Law = std::tuple_element_t<I, NormalLaws>;
  if constexpr (I + 1 == kNormalLawCount)
    return f.template operator()<Law>();
  else if (static_cast<std::size_t>(model) == I)
    return f.template operator()<Law>();
  else
    return with_normal_law<I + 1>(model, std::forward<F>(f));
}

/// The config names of the laws, in table order (dem.normal_model's choices).
inline std::vector<std::string> normal_law_names() {
  return std::apply([](auto... law) { return std::vector<std::string>{decltype(law)::kName...}; },
                    NormalLaws{});
}

/// "A, B or C" of the laws' labels (dem.normal_model's description).
inline std::string normal_law_labels() {
  const std::vector<std::string> labels = std::apply(
      [](auto... law) { return std::vector<std::string>{decltype(law)::kLabel...}; }, NormalLaws{});
  std::string s;
  for (std::size_t k = 0; k < labels.size(); ++k)
    s += (k == 0 ? "" : k + 1 == labels.size() ? " or " : ", ") + labels[k];
  return s;
}

/// The law named `name` (one of normal_law_names()).
inline NormalModel normal_model_named(const std::string& name) {
  const std::vector<std::string> names = normal_law_names();
  std::size_t k = 0;
  while (k + 1 < names.size() && names[k] != name) ++k;
  return static_cast<NormalModel>(k);
}

/// Whether the lane loop serves law `model`.
inline bool normal_law_has_lanes(NormalModel model) {
  return with_normal_law(model, []<class Law>() { return Law::kLanes; });
}

/// The parameters of every law of the table, one after another.
template <class T, class Laws = NormalLaws>
struct NormalParamsOf;
template <class T, class... Laws>
struct NormalParamsOf<T, std::tuple<Laws...>> {
  using type = std::tuple<typename Laws::template ParamsOf<T>...>;
};

}  // namespace granflow::dem
