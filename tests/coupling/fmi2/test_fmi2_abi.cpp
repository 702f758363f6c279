// The project's FMI 2.0 declarations (coupling/fmi2/fmi2_abi.h, written from the specification)
// against the standard's own headers (the FMI 2.0 release, in SSCM_FMI2_HEADERS_DIR): every one of
// the 34 Co-Simulation function types must be the same function type, every platform type the
// same type, the enums the same values and size, and fmi2CallbackFunctions the same layout. The
// checks are static_asserts: a mismatch does not compile. The standard's headers are included in
// a namespace of their own, since both declare the same names; its unnamed enums are distinct
// C++ types from ours, so function types are compared after mapping each enum to its underlying
// type and the standard's callback struct to ours (once its layout is checked), which is what
// the C ABI sees.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdlib>
#include <type_traits>

#include "coupling/fmi2/fmi2_abi.h"

namespace standard {
#include "fmi2Functions.h"
}  // namespace standard

namespace {

// The standard's struct is mapped onto ours once its fields are shown to match.
static_assert(sizeof(standard::fmi2CallbackFunctions) == sizeof(::fmi2CallbackFunctions));
static_assert(offsetof(standard::fmi2CallbackFunctions, logger) == offsetof(::fmi2CallbackFunctions, logger));
static_assert(offsetof(standard::fmi2CallbackFunctions, allocateMemory) ==
              offsetof(::fmi2CallbackFunctions, allocateMemory));
static_assert(offsetof(standard::fmi2CallbackFunctions, freeMemory) ==
              offsetof(::fmi2CallbackFunctions, freeMemory));
static_assert(offsetof(standard::fmi2CallbackFunctions, stepFinished) ==
              offsetof(::fmi2CallbackFunctions, stepFinished));
static_assert(offsetof(standard::fmi2CallbackFunctions, componentEnvironment) ==
              offsetof(::fmi2CallbackFunctions, componentEnvironment));

template <class T, class = void>
struct Abi {
  using type = T;
};
template <class T>
struct Abi<T, std::enable_if_t<std::is_enum_v<T>>> {
  using type = std::underlying_type_t<T>;
};
template <>
struct Abi<standard::fmi2CallbackFunctions> {
  using type = ::fmi2CallbackFunctions;
};
template <class T>
struct Abi<T*> {
  using type = typename Abi<T>::type*;
};
template <class T>
struct Abi<const T> {
  using type = const typename Abi<T>::type;
};
template <class R, class... A>
struct Abi<R(A...)> {
  using type = typename Abi<R>::type(typename Abi<A>::type...);
};
template <class R, class... A>
struct Abi<R(A..., ...)> {
  using type = typename Abi<R>::type(typename Abi<A>::type..., ...);
};
template <class T>
using abi_t = typename Abi<T>::type;

// The struct's fields, through the mapping.
static_assert(std::is_same_v<abi_t<standard::fmi2CallbackLogger>, abi_t<::fmi2CallbackLogger>>);
static_assert(
    std::is_same_v<abi_t<standard::fmi2CallbackAllocateMemory>, abi_t<::fmi2CallbackAllocateMemory>>);
static_assert(std::is_same_v<abi_t<standard::fmi2CallbackFreeMemory>, abi_t<::fmi2CallbackFreeMemory>>);
static_assert(std::is_same_v<abi_t<standard::fmi2StepFinished>, abi_t<::fmi2StepFinished>>);

// Platform types.
static_assert(std::is_same_v<standard::fmi2Component, ::fmi2Component>);
static_assert(std::is_same_v<standard::fmi2ComponentEnvironment, ::fmi2ComponentEnvironment>);
static_assert(std::is_same_v<standard::fmi2FMUstate, ::fmi2FMUstate>);
static_assert(std::is_same_v<standard::fmi2ValueReference, ::fmi2ValueReference>);
static_assert(std::is_same_v<standard::fmi2Real, ::fmi2Real>);
static_assert(std::is_same_v<standard::fmi2Integer, ::fmi2Integer>);
static_assert(std::is_same_v<standard::fmi2Boolean, ::fmi2Boolean>);
static_assert(std::is_same_v<standard::fmi2Char, ::fmi2Char>);
static_assert(std::is_same_v<standard::fmi2String, ::fmi2String>);
static_assert(std::is_same_v<standard::fmi2Byte, ::fmi2Byte>);

// Enums: same size and values.
static_assert(sizeof(standard::fmi2Status) == sizeof(::fmi2Status));
static_assert(standard::fmi2OK == 0 && standard::fmi2Warning == 1 && standard::fmi2Discard == 2 &&
              standard::fmi2Error == 3 && standard::fmi2Fatal == 4 && standard::fmi2Pending == 5);
static_assert(::fmi2OK == 0 && ::fmi2Warning == 1 && ::fmi2Discard == 2 && ::fmi2Error == 3 &&
              ::fmi2Fatal == 4 && ::fmi2Pending == 5);
static_assert(sizeof(standard::fmi2Type) == sizeof(::fmi2Type));
constexpr int as_int(auto e) { return static_cast<int>(e); }
static_assert(as_int(standard::fmi2ModelExchange) == as_int(::fmi2ModelExchange) &&
              as_int(standard::fmi2CoSimulation) == as_int(::fmi2CoSimulation));
static_assert(sizeof(standard::fmi2StatusKind) == sizeof(::fmi2StatusKind));
static_assert(as_int(standard::fmi2DoStepStatus) == as_int(::fmi2DoStepStatus) &&
              as_int(standard::fmi2PendingStatus) == as_int(::fmi2PendingStatus) &&
              as_int(standard::fmi2LastSuccessfulTime) == as_int(::fmi2LastSuccessfulTime) &&
              as_int(standard::fmi2Terminated) == as_int(::fmi2Terminated));

// The 34 function types.
#define SSCM_SAME_TYPE(name)                                                                  \
  static_assert(std::is_same_v<abi_t<standard::fmi2##name##TYPE>, abi_t<::fmi2##name##TYPE>>, \
                "fmi2" #name "TYPE differs from the FMI 2.0 standard's");
SSCM_FMI2_FUNCTIONS(SSCM_SAME_TYPE)
#undef SSCM_SAME_TYPE

// The mapping still tells function types apart (so the checks above can fail): a different
// signature, an argument of another width, a lost const.
static_assert(!std::is_same_v<abi_t<standard::fmi2DoStepTYPE>, abi_t<::fmi2GetRealTYPE>>);
static_assert(!std::is_same_v<abi_t<void(int)>, abi_t<void(long)>>);
static_assert(!std::is_same_v<abi_t<void(const double*)>, abi_t<void(double*)>>);

#define SSCM_COUNT(name) +1
constexpr int kFunctions = 0 SSCM_FMI2_FUNCTIONS(SSCM_COUNT);
#undef SSCM_COUNT

TEST(Fmi2Abi, TheThirtyFourFunctionTypesMatchTheStandardHeaders) {
  // Everything above is checked at compile time; this counts the list the checks ran over.
  EXPECT_EQ(kFunctions, 34);
}

}  // namespace
