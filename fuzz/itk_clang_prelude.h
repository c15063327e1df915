// Pre-included (-include) in labelmesh_io's sources in the fuzz build only (LABELMESH_FUZZ,
// clang): Debian's ITK 5.2 ships its compiler detection header for gcc alone and stops with
// "Unsupported compiler" under clang. ITK's GNU branch only maps gcc versions to C++ feature
// macros, all of which clang 14 supports, so that header is read once here with clang's macros
// masked as gcc 12's, then restored; its include guard makes ITK's own includes of it no-ops.
#pragma once
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wbuiltin-macro-redefined"
#pragma push_macro("__clang__")
#pragma push_macro("__GNUC__")
#pragma push_macro("__GNUC_MINOR__")
#undef __clang__
#undef __GNUC__
#undef __GNUC_MINOR__
#define __GNUC__ 12
#define __GNUC_MINOR__ 2
#include <itk_compiler_detection.h>
#pragma pop_macro("__GNUC_MINOR__")
#pragma pop_macro("__GNUC__")
#pragma pop_macro("__clang__")
#pragma clang diagnostic pop
