// Two pieces of work at once: the bidirectional LSTM's two directions, at
// inference and in training.
#pragma once

#include <exception>
#include <thread>

namespace a2b {

// Runs `beside` on a second thread while `here` runs on this one; when both
// have ended, rethrows the exception of either (here's first), so that an
// error in one direction is reported like any other instead of ending the
// process.
template <class Beside, class Here>
void side_by_side(Beside beside, Here here) {
  std::exception_ptr beside_error, here_error;
  std::thread thread([&] {
    try {
      beside();
    } catch (...) {
      beside_error = std::current_exception();
    }
  });
  try {
    here();
  } catch (...) {
    here_error = std::current_exception();
  }
  thread.join();
  if (here_error) std::rethrow_exception(here_error);
  if (beside_error) std::rethrow_exception(beside_error);
}

}  // namespace a2b
