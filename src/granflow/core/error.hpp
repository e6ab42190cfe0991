#pragma once
// The two kinds of failure a user sees: bad input (exit 2) and a run that failed (exit 1).
#include <stdexcept>
#include <string>

namespace granflow {

/// Bad input: a malformed case file, an unknown key, a value out of range, an inconsistent case.
/// The message names the file:line, key, value and what is allowed. Exit code 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A run that failed: a blow-up, a non-finite value, an I/O failure. Exit code 1.
struct RunError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A RunError that every rank of an MPI run raises at the same point: a blow-up found by the
/// health check, whose verdict the ranks share. Each rank can then stop cleanly.
struct CollectiveRunError : RunError {
  using RunError::RunError;
};

}  // namespace granflow
