#pragma once
// An event sink for the executor tests that keeps every event, thread-safely.
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cloudforge/pipeline/events.hpp"
#include "cloudforge/pipeline/executor.hpp"

namespace cloudforge::test {

struct RecordedEvents {
  std::mutex m;
  std::vector<nlohmann::json> events;
  pipeline::EventSink sink() {
    return [this](const nlohmann::json& e) {
      std::lock_guard lock(m);
      events.push_back(e);
    };
  }
  // The stage tags of the events named `kind`, in order.
  std::vector<std::string> of_kind(std::string_view kind) {
    std::vector<std::string> stages;
    for (const nlohmann::json& e : events) {
      if (pipeline::events::is(e, kind))
        stages.push_back(e.value(pipeline::events::field::kStage, ""));
    }
    return stages;
  }
};

}  // namespace cloudforge::test
