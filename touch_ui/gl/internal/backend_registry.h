// Backends registered by name (displays, touch inputs): a small thread-safe table of factories,
// filled with the built-in backends and open to register_*() for more.
#pragma once

#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace cs::touch_ui {

template <typename Factory>
class BackendRegistry {
 public:
  explicit BackendRegistry(std::vector<std::pair<std::string, Factory>> builtin)
      : factories_(std::move(builtin)) {}

  // Adds `name`; false for an empty name or factory, or a name already registered (the first
  // stays), as every registry of the kiosk does.
  bool add(const std::string& name, Factory factory) {
    if (name.empty() || !factory) return false;
    std::lock_guard lock(mutex_);
    for (const auto& entry : factories_)
      if (entry.first == name) return false;
    factories_.emplace_back(name, std::move(factory));
    return true;
  }

  std::vector<std::string> names() const {
    std::lock_guard lock(mutex_);
    std::vector<std::string> out;
    for (const auto& entry : factories_) out.push_back(entry.first);
    return out;
  }

  // The factory registered as `name`, or an empty one; `known` lists every name ("a, b").
  Factory find(const std::string& name, std::string& known) const {
    std::lock_guard lock(mutex_);
    Factory found;
    known.clear();
    for (const auto& [n, f] : factories_) {
      known += (known.empty() ? "" : ", ") + n;
      if (n == name) found = f;
    }
    return found;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::pair<std::string, Factory>> factories_;
};

}  // namespace cs::touch_ui
