#pragma once
// The model rispad builds its controller plans (Riccati tables) from: the configuration's [model] at start,
// replaced by `rispactl reload-model` (reload_model_command.hpp) without a restart. Programs built before a
// reload keep the plan (and model) they were built with; every plan built after it uses the new model. Read
// and replaced off the control thread only (it locks), which only ever sees finished plans.

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "rispa/model/ring_parameters.hpp"

namespace rispa::daemon {

class ModelInUse {
 public:
  ModelInUse(model::RingParameters model, std::string source)
      : model_(std::make_shared<const model::RingParameters>(std::move(model))), source_(std::move(source)) {}

  [[nodiscard]] std::shared_ptr<const model::RingParameters> get() const {
    const std::lock_guard lock(mutex_);
    return model_;
  }
  // Where the model in use was read from (the configuration and its includes), and how often it was reloaded.
  [[nodiscard]] std::pair<std::string, uint64_t> source() const {
    const std::lock_guard lock(mutex_);
    return {source_, reloads_};
  }
  // What replace() undoes with restore(): the model, its source and the reload count before it.
  struct Previous {
    std::shared_ptr<const model::RingParameters> model;
    std::string source;
    uint64_t reloads = 0;
  };
  Previous replace(model::RingParameters model, std::string source) {
    auto fresh = std::make_shared<const model::RingParameters>(std::move(model));
    const std::lock_guard lock(mutex_);
    Previous previous{std::move(model_), std::move(source_), reloads_};
    model_ = std::move(fresh);
    source_ = std::move(source);
    ++reloads_;
    return previous;
  }
  void restore(Previous previous) {
    const std::lock_guard lock(mutex_);
    model_ = std::move(previous.model);
    source_ = std::move(previous.source);
    reloads_ = previous.reloads;
  }

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<const model::RingParameters> model_;
  std::string source_;
  uint64_t reloads_ = 0;
};

}  // namespace rispa::daemon
