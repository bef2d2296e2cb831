// SPDX-License-Identifier: AGPL-3.0-or-later
#include <nlohmann/json.hpp>

#include "tetdrill/haptics/simulator.h"

namespace tetdrill::haptics {
namespace {

nlohmann::json q3(const Quantiles& q) { return {{"p50", q.p50}, {"p99", q.p99}, {"max", q.max}}; }
nlohmann::json q4(const Quantiles& q) {
  return {{"p50", q.p50}, {"p99", q.p99}, {"p999", q.p999}, {"max", q.max}};
}

}  // namespace

std::string statsToJson(const SimulationStats& s) {
  nlohmann::json j;
  j["haptic"] = {{"target_hz", s.targetHz},
                 {"achieved_hz", s.achievedHz},
                 {"ticks", s.ticks},
                 {"late_ticks", s.lateTicks},
                 {"skipped_ticks", s.skippedTicks},
                 {"on_time_fraction", s.onTimeFraction},
                 {"late_threshold_us", s.lateThresholdUs},
                 {"period_us", q4(s.periodUs)},
                 {"tick_us", q3(s.tickUs)},
                 {"realtime_priority", s.realtimePriority}};
  j["collision"] = {{"hz", s.collisionHz},
                    {"steps", s.collisionSteps},
                    {"step_us",
                     {{"p50", s.collisionStepUs.p50},
                      {"p99", s.collisionStepUs.p99},
                      {"max", s.collisionStepUs.max}}}};
  j["contact_to_force_latency_us"] = q3(s.contactToForceUs);
  j["max_force_n"] = s.maxForceN;
  j["force_limit_n"] = s.forceLimitN;
  j["clamped_ticks"] = s.clampedTicks;
  j["stale_ticks"] = s.staleTicks;
  j["device"] = {
      {"name", s.device}, {"lost_events", s.deviceLostEvents}, {"lost_ticks", s.deviceLostTicks}};
  j["erosion_events"] = s.erosionEvents;
  j["rejected_device_samples"] = s.rejectedSamples;
  j["rejected_sweeps"] = s.rejectedSweeps;
  j["removed_volume_mm3"] = s.removedVolumeMm3;
  j["remaining_volume_mm3"] = s.remainingVolumeMm3;
  j["consumer"] = {{"changed_roots_received", s.changedRootsReceived},
                   {"overflows", s.consumerOverflows}};
  // Step surfaces (collision -> renderer): dropped ones were full-queue drops whose cells and
  // capsules went with a later entry; roots_owed_at_end never got through.
  j["surfaces"] = {{"published", s.surfacesPublished},
                   {"dropped", s.surfacesDropped},
                   {"roots_owed_at_end", s.surfaceRootsOwedAtEnd},
                   {"queue_capacity", s.surfaceQueueCapacity}};
  j["duration_s"] = s.durationS;
  j["forces_finite"] = s.allForcesFinite;
  if (s.drillModel) {  // the drill model (issue 13): only when a burr or a pedal was chosen
    j["burr"] = {{"id", s.burr.empty() ? nlohmann::json() : nlohmann::json(s.burr)},
                 {"specific_energy_j_per_mm3", s.specificEnergyJPerMm3}};
    j["drill"] = {
        {"mean_rpm", s.meanRpm},
        {"peak_rpm", s.peakRpm},
        {"time_stalled_s", s.timeStalledS},
        {"pedal", s.pedal.empty() ? nlohmann::json("spin button") : nlohmann::json(s.pedal)}};
  }
  return j.dump(2) + "\n";
}

}  // namespace tetdrill::haptics
