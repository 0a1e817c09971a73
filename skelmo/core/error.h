#pragma once
// Errors thrown by the library. The library never exits; `main` maps them to exit codes:
// InputError (bad input files, bad config, bad arguments) -> 2, Interrupted -> 130, any other
// exception -> 1.
// Messages are one line and name the place, the key or element, the value and the rule:
//   configs/x.yaml:3:3: model.injection.enabeld: unknown key (known: enabled, mask, heads)
#include <stdexcept>
#include <string>

namespace skelmo {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Something the user gave us is wrong: a file, a config value, an argument.
class InputError : public Error {
 public:
  using Error::Error;
};

class ConfigError : public InputError {
 public:
  using InputError::InputError;
};

// Ctrl-C stopped the work after saving what it had (a training run's checkpoint). 130 = 128 +
// SIGINT, as shells report it: a script can tell a stopped run from a finished one.
class Interrupted : public Error {
 public:
  using Error::Error;
};

}  // namespace skelmo
