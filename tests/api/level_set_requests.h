// Small level-set requests the api tests share (capture_kinds_test, intermediate_codec_test):
// the game of two identical cars and the chapter VI game on coarse grids, each a capture
// region of its own (kind "capture_region") or one that another kind depends on.
#ifndef PKBARRIER_TESTS_API_LEVEL_SET_REQUESTS_H_
#define PKBARRIER_TESTS_API_LEVEL_SET_REQUESTS_H_

#include <string>

#include <nlohmann/json.hpp>

namespace pkbarrier::api {

// The game of two identical cars on a coarse grid: fast enough for a unit test.
inline nlohmann::json Air3d(const std::string& kind) {
  nlohmann::json doc = {{"kind", kind},
              {"game",
               {{"pursuer", {{"speed_ft_s", 5}, {"turn_rate_rad_s", 1}}},
                {"evader", {{"speed_ft_s", 5}, {"turn_rate_rad_s", 1}}},
                {"target", {{"type", "circle"}, {"radius_ft", 5}}}}}};
  const nlohmann::json computation = {{"grid", {{"x_ft", {{"min", -6}, {"max", 20}, {"nodes", 27}}},
                                      {"y_ft", {{"min", -10}, {"max", 10}, {"nodes", 21}}},
                                      {"psi_nodes", 24}}},
                            {"scheme", {{"spatial", "eno2"}, {"time", "rk2"}}},
                            {"horizon_s", 2.8}};
  if (kind == "capture_region") {
    doc.update(computation);
  } else {
    doc["capture_region"] = computation;
  }
  return doc;
}

// The chapter VI aircraft (both F-4E, thrust and drag) on a coarse 5-D grid: seconds, not minutes.
inline nlohmann::json VvLevelSet(const std::string& kind) {
  nlohmann::json doc = {{"kind", kind},
              {"game",
               {{"model", "variable_velocity"},
                {"pursuer", {{"speed_ft_s", 850}}},
                {"evader", {{"speed_ft_s", 780}}},
                {"target", {{"pk", 0.5555555555555556}, {"boresight_tolerance_deg", 10}}}}}};
  const nlohmann::json computation = {{"grid",
                             {{"x_ft", {{"min", -9000}, {"max", -1000}, {"nodes", 11}}},
                              {"y_ft", {{"min", -6000}, {"max", 6000}, {"nodes", 13}}},
                              {"psi_nodes", 19},
                              {"pursuer_speed_ft_s", {{"min", 700}, {"max", 930}, {"nodes", 5}}},
                              {"evader_speed_ft_s", {{"min", 650}, {"max", 900}, {"nodes", 5}}}}},
                            {"horizon_s", 4}};
  if (kind == "capture_region") {
    doc.update(computation);
    doc["output"] = {{"isosurface", false}};
  } else {
    doc["capture_region"] = computation;
  }
  return doc;
}

}  // namespace pkbarrier::api

#endif  // PKBARRIER_TESTS_API_LEVEL_SET_REQUESTS_H_
