// Named extension points of a job's components, reachable from plug-ins, stage factories and
// validation hooks without the Stage API knowing any of them.
//
// A component that can be extended (ikeer_refine's loss registry, say) is put here under a
// name by whoever wires the built-ins together; a plug-in finds it by name and type and adds
// to it while the job is being opened; afterwards the job hands it to stages read-only.
//
//   extensions.Provide("losses", std::make_shared<retarget::LossRegistry>());
//   if (auto* losses = ctx->extensions->Find<retarget::LossRegistry>("losses")) ...
//
// Thread-safety: filled on one thread while the job is opened; read-only after that.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <typeindex>
#include <utility>

namespace ikeer::curation {

class Extensions {
 public:
  // Puts `point` under `name` (replacing what was there).
  template <class T>
  void Provide(const std::string& name, std::shared_ptr<T> point) {
    points_[name] = {std::type_index(typeid(T)), std::static_pointer_cast<void>(std::move(point))};
  }
  // The point under `name` if it is a T; null when absent or of another type.
  template <class T>
  T* Find(const std::string& name) {
    auto it = points_.find(name);
    if (it == points_.end() || it->second.type != std::type_index(typeid(T))) return nullptr;
    return static_cast<T*>(it->second.ptr.get());
  }
  template <class T>
  const T* Find(const std::string& name) const {
    return const_cast<Extensions*>(this)->Find<T>(name);
  }
  // The point as a shared pointer (for resources that must outlive the job's set-up).
  template <class T>
  std::shared_ptr<const T> Share(const std::string& name) const {
    auto it = points_.find(name);
    if (it == points_.end() || it->second.type != std::type_index(typeid(T))) return nullptr;
    return std::static_pointer_cast<const T>(it->second.ptr);
  }

 private:
  struct Point {
    std::type_index type = std::type_index(typeid(void));
    std::shared_ptr<void> ptr;
  };
  std::map<std::string, Point> points_;
};

}  // namespace ikeer::curation
