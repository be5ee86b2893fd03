#include "pkbarrier/api/json_output.h"

#include <cmath>
#include <utility>
#include <vector>

#include "pkbarrier/api/errors.h"
#include "pkbarrier/api/violation.h"

namespace pkbarrier::api {

nlohmann::json FiniteNumber(double value, std::string_view what) {
  if (!std::isfinite(value)) throw NonFiniteNumberError(std::string(what));
  return value;
}

nlohmann::json FiniteArray(const Eigen::Vector4d& v, std::string_view what) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) {
    out.push_back(FiniteNumber(v[i], std::string(what) + "/" + std::to_string(i)));
  }
  return out;
}

nlohmann::json FiniteArray(const Eigen::Matrix<double, 6, 1>& v, std::string_view what) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) {
    out.push_back(FiniteNumber(v[i], std::string(what) + "/" + std::to_string(i)));
  }
  return out;
}

void RequireFinite(const nlohmann::json& document) {
  std::vector<std::pair<const nlohmann::json*, std::string>> stack{{&document, ""}};
  while (!stack.empty()) {
    auto [node, pointer] = std::move(stack.back());
    stack.pop_back();
    if (node->is_number_float()) {
      if (!std::isfinite(node->get<double>())) throw NonFiniteNumberError(pointer);
    } else if (node->is_object()) {
      for (auto it = node->begin(); it != node->end(); ++it) {
        stack.emplace_back(&it.value(), AppendPointer(pointer, it.key()));
      }
    } else if (node->is_array()) {
      for (std::size_t i = 0; i < node->size(); ++i) {
        stack.emplace_back(&(*node)[i], AppendPointer(pointer, std::to_string(i)));
      }
    }
  }
}

std::string DumpJson(const nlohmann::json& document, int indent) {
  RequireFinite(document);
  return document.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace pkbarrier::api
