// The embedded OpenAPI document (api/openapi/openapi.json): valid JSON, OpenAPI 3.1, every
// route of the service, and a request schema that agrees with the code that parses
// requests (kinds, list limits, defaults, examples). tools/lint_openapi.sh lints the same
// file with Redocly CLI; this test keeps it honest against the C++ contract.
#include "pkbarrier/api/openapi.h"

#include <cmath>
#include <fstream>
#include <map>
#include <iterator>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "pkbarrier/api/options.h"
#include "pkbarrier/api/request.h"
#include "pkbarrier/api/validation.h"
#include "pkbarrier/api/version.h"
#include "pkbarrier/backward.h"
#include "pkbarrier/dispersal.h"
#include "pkbarrier/endpoints.h"
#include "pkbarrier/partition.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

const json& Document() {
  static const json document = json::parse(OpenApiDocument());
  return document;
}

const json& Schema(const std::string& name) { return Document().at("components").at("schemas").at(name); }

// Every analysis kind of the C++ enum, by walking it through AnalysisKindToString.
std::set<std::string> CodeKinds() {
  std::set<std::string> kinds;
  for (AnalysisKind kind : kAllAnalysisKinds) {
    kinds.insert(AnalysisKindToString(kind));
  }
  return kinds;
}

// Collects every "$ref" value in `value`.
void CollectRefs(const json& value, std::vector<std::string>* refs) {
  if (value.is_object()) {
    for (auto it = value.begin(); it != value.end(); ++it) {
      if (it.key() == "$ref" && it.value().is_string()) {
        refs->push_back(it.value().get<std::string>());
      } else {
        CollectRefs(it.value(), refs);
      }
    }
  } else if (value.is_array()) {
    for (const json& element : value) CollectRefs(element, refs);
  }
}

TEST(OpenApiTest, IsAnOpenApi31JsonDocument) {
  ASSERT_FALSE(OpenApiDocument().empty());
  ASSERT_TRUE(json::accept(OpenApiDocument()));
  const json& doc = Document();
  EXPECT_EQ(doc.at("openapi"), "3.1.0");
  EXPECT_TRUE(doc.at("info").at("title").is_string());
  // The document describes this build.
  EXPECT_EQ(doc.at("info").at("version"), kCodeVersion);
  EXPECT_EQ(Schema("AnalysisResult").at("properties").at("schema_version").at("const"), kSchemaVersion);
}

// The embedding (api/openapi/embed_openapi.cmake: raw string pieces split at line ends)
// reproduces the checked-in file byte for byte.
TEST(OpenApiTest, EmbedsTheCheckedInFileExactly) {
  std::ifstream file(PKB_TEST_DATA_DIR "/../../api/openapi/openapi.json", std::ios::binary);
  ASSERT_TRUE(file) << "api/openapi/openapi.json not found";
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  EXPECT_EQ(OpenApiDocument().size(), text.size());
  EXPECT_TRUE(OpenApiDocument() == text);
}

TEST(OpenApiTest, DescribesEveryRoute) {
  const std::vector<std::pair<std::string, std::string>> routes = {
      {"/v1/analyses", "post"},
      {"/v1/operations", "get"},
      {"/v1/operations/{id}", "get"},
      {"/v1/operations/{id}:cancel", "post"},
      {"/v1/batches/{id}:cancel", "post"},
      {"/v1/operations/{id}/events", "get"},
      {"/v1/results/{hash}", "get"},
      {"/v1/results/{hash}/values.nc", "get"},
      {"/v1/results/{hash}/isosurface.ply", "get"},
      {"/v1/results/{hash}/isosurface.vtk", "get"},
      {"/v1/batches", "post"},
      {"/v1/batches/{id}", "get"},
      {"/v1/batches/{id}/results", "get"},
      {"/v1/batches/{id}/summary", "get"},
      {"/openapi.json", "get"},
      {"/metrics", "get"},
      {"/livez", "get"},
      {"/readyz", "get"},
  };
  const json& paths = Document().at("paths");
  for (const auto& [path, method] : routes) {
    ASSERT_TRUE(paths.contains(path)) << path;
    EXPECT_TRUE(paths.at(path).contains(method)) << method << " " << path;
  }
}

// Redocly's operation-4xx-response rule is off for the probes (redocly.yaml); every /v1
// operation has client errors and must describe at least one.
TEST(OpenApiTest, EveryV1OperationDescribesA4xxResponse) {
  for (const auto& [path, item] : Document().at("paths").items()) {
    if (path.rfind("/v1/", 0) != 0) continue;
    for (const auto& [method, operation] : item.items()) {
      bool has_4xx = false;
      for (const auto& [code, response] : operation.at("responses").items()) {
        has_4xx = has_4xx || (code.size() == 3 && code[0] == '4');
      }
      EXPECT_TRUE(has_4xx) << method << " " << path;
    }
  }
}

TEST(OpenApiTest, EveryLocalReferenceResolves) {
  std::vector<std::string> refs;
  CollectRefs(Document(), &refs);
  EXPECT_FALSE(refs.empty());
  for (const std::string& ref : refs) {
    ASSERT_EQ(ref.rfind("#/", 0), 0U) << ref;
    EXPECT_TRUE(Document().contains(json::json_pointer(ref.substr(1)))) << ref;
  }
}

TEST(OpenApiTest, KindEnumIsExactlyTheKindsTheParserAccepts) {
  const json& enumeration = Schema("AnalysisKind").at("enum");
  std::set<std::string> documented;
  for (const json& kind : enumeration) documented.insert(kind.get<std::string>());
  EXPECT_EQ(documented.size(), enumeration.size()) << "duplicate kinds in the enum";
  EXPECT_EQ(documented, CodeKinds());
  for (const std::string& name : documented) {
    AnalysisKind kind = AnalysisKind::kEndpoints;
    ASSERT_TRUE(StringToAnalysisKind(name, &kind)) << name;
    EXPECT_EQ(AnalysisKindToString(kind), name);
  }
  AnalysisKind unchanged = AnalysisKind::kPartition;
  EXPECT_FALSE(StringToAnalysisKind("capture", &unchanged));

  // The request is one schema per kind, selected by the "kind" discriminator.
  const json& request = Schema("AnalysisRequest");
  EXPECT_EQ(request.at("discriminator").at("propertyName"), "kind");
  std::set<std::string> mapped;
  for (const auto& [kind, ref] : request.at("discriminator").at("mapping").items()) {
    mapped.insert(kind);
    const json& variant = Document().at(json::json_pointer(ref.get<std::string>().substr(1)));
    EXPECT_EQ(variant.at("properties").at("kind").at("const"), kind) << ref;
    EXPECT_EQ(variant.at("additionalProperties"), false) << ref << ": unknown fields are violations";
  }
  EXPECT_EQ(mapped, CodeKinds());
  EXPECT_EQ(request.at("oneOf").size(), CodeKinds().size());
}

TEST(OpenApiTest, ListLimitsMatchTheParser) {
  auto list_max = [](const json& value_list) { return value_list.at("oneOf").at(0).at("maxItems").get<int>(); };
  EXPECT_EQ(list_max(Schema("EndpointsRequest").at("properties").at("nu")), kMaxNuValues);
  EXPECT_EQ(list_max(Schema("TrajectoriesRequest").at("properties").at("nu")), kMaxTrajectoryNuValues);
  EXPECT_EQ(Schema("TrajectoriesRequest").at("properties").at("end_points").at("maxItems"), kMaxTrajectories);
  EXPECT_EQ(Schema("Band").at("properties").at("end_speeds").at("maxItems"), kMaxEndSpeedPairs);
  EXPECT_EQ(list_max(Schema("Loci").at("properties").at("pk")), kMaxLociContours);
  EXPECT_EQ(list_max(Schema("Loci").at("properties").at("contour_semi_minor_ft")), kMaxLociContours);
  EXPECT_EQ(Schema("EndpointsRequest").at("properties").at("nu").at("oneOf").at(0).at("items").at("maximum"),
            kMaxAbsNu);
}

TEST(OpenApiTest, DefaultsMatchTheCore) {
  auto def = [](const std::string& schema, const std::string& field) {
    return Schema(schema).at("properties").at(field).at("default");
  };
  const BackwardOptions backward;
  EXPECT_EQ(def("Integration", "rtol"), backward.rtol);
  EXPECT_EQ(def("Integration", "horizon_s"), backward.horizon_s);
  EXPECT_EQ(def("Integration", "sample_spacing_s"), backward.sample_spacing_s);
  EXPECT_EQ(def("Integration", "max_steps"), backward.max_steps);
  EXPECT_EQ(def("SearchIntegration", "max_steps"), backward.max_steps);
  EXPECT_FALSE(Schema("SearchIntegration").at("properties").contains("horizon_s"));
  const DispersalOptions dispersal;
  EXPECT_EQ(def("Search", "nu_min"), dispersal.nu_min);
  EXPECT_EQ(def("Search", "nu_max"), dispersal.nu_max);
  EXPECT_EQ(def("Search", "nu_samples"), dispersal.nu_samples);
  EXPECT_EQ(def("Search", "max_dwell_s"), dispersal.max_dwell_s);
  EXPECT_EQ(def("Search", "dwell_samples"), dispersal.dwell_samples);
  EXPECT_EQ(def("Search", "horizon_s"), dispersal.search_horizon_s);
  const PartitionOptions partition;
  EXPECT_EQ(def("Band", "singular_family_samples"), partition.singular_family_samples);
  EXPECT_EQ(def("Band", "bins"), partition.band_bins);
  EXPECT_EQ(def("Band", "horizon_s"), partition.band_horizon_s);
  EXPECT_EQ(def("EndpointsRequest", "forward_check_s"), EndPointOptions{}.forward_check_s);
  const AircraftParameters aircraft;
  EXPECT_EQ(def("AircraftParameters", "weight_lb"), aircraft.weight_lb);
  EXPECT_EQ(def("AircraftParameters", "wing_area_ft2"), aircraft.wing_area_ft2);
  EXPECT_EQ(def("AircraftParameters", "pilot_load_limit"), aircraft.pilot_load_limit);
  const TargetRequest target;
  EXPECT_EQ(def("Target", "contour_semi_minor_ft"), target.contour_semi_minor_ft);
  EXPECT_EQ(def("ContourModel", "offset_ft"), target.contour_model.offset_ft);
  EXPECT_EQ(def("ContourModel", "eccentricity"), target.contour_model.eccentricity_k);
  EXPECT_EQ(def("ContourModel", "zero_contour_semi_minor_ft"), target.contour_model.zero_contour_semi_minor_ft);
  const GameRequest game;
  EXPECT_EQ(def("Game", "altitude_ft"), game.altitude_ft);
  EXPECT_EQ(def("Game", "model"), VelocityModelToString(game.model));
}

// Every option table (api/src/option_tables.cc: the rows that read, default and write each
// option) agrees with the schema that documents it: each row is a property of its type,
// with the table's bounds (the union over the models when a table differs by model), its
// choices, and its default (the constant-velocity one); required rows are required.
TEST(OpenApiTest, OptionTablesMatchTheirSchemas) {
  using options::OptionType;
  struct Union {
    options::OptionInfo row;  // the first (constant-velocity) row, its bounds widened
  };
  std::map<std::pair<std::string, std::string>, Union> rows;
  std::vector<std::pair<std::string, std::string>> order;
  for (const options::DocumentedOptions& table : options::DocumentedOptionTables()) {
    ASSERT_TRUE(Document().contains(json::json_pointer(table.schema_pointer))) << table.schema_pointer;
    for (const options::OptionInfo& row : table.rows) {
      const auto key = std::make_pair(table.schema_pointer, row.name);
      auto it = rows.find(key);
      if (it == rows.end()) {
        rows.emplace(key, Union{row});
        order.push_back(key);
        continue;
      }
      options::Bounds& b = it->second.row.bounds;
      if (row.bounds.lo < b.lo || (row.bounds.lo == b.lo && !row.bounds.lo_open)) {
        b.lo = row.bounds.lo;
        b.lo_open = row.bounds.lo_open;
      }
      if (row.bounds.hi > b.hi || (row.bounds.hi == b.hi && !row.bounds.hi_open)) {
        b.hi = row.bounds.hi;
        b.hi_open = row.bounds.hi_open;
      }
    }
  }
  EXPECT_GE(order.size(), 50u);  // every option set of the contract
  for (const auto& key : order) {
    const options::OptionInfo& row = rows.at(key).row;
    const std::string where = key.first + " " + row.name;
    const json& schema = Document().at(json::json_pointer(key.first));
    if (!schema.at("properties").contains(row.name)) {
      ADD_FAILURE() << where << " is not in the schema";
      continue;
    }
    const json& p = schema.at("properties").at(row.name);
    switch (row.type) {
      case OptionType::kNumber: EXPECT_EQ(p.value("type", ""), "number") << where; break;
      case OptionType::kInteger: EXPECT_EQ(p.value("type", ""), "integer") << where; break;
      case OptionType::kBoolean: EXPECT_EQ(p.value("type", ""), "boolean") << where; break;
      case OptionType::kChoice: {
        EXPECT_EQ(p.value("type", ""), "string") << where;
        ASSERT_TRUE(p.contains("enum")) << where;
        EXPECT_EQ(p.at("enum").get<std::set<std::string>>(), std::set<std::string>(row.choices.begin(), row.choices.end()))
            << where;
        break;
      }
    }
    if (row.type == OptionType::kNumber || row.type == OptionType::kInteger) {
      const options::Bounds& b = row.bounds;
      if (std::isfinite(b.lo)) {
        const char* name = b.lo_open ? "exclusiveMinimum" : "minimum";
        EXPECT_TRUE(p.contains(name) && p.at(name).get<double>() == b.lo) << where << ": " << name << " " << b.lo;
      } else {
        EXPECT_FALSE(p.contains("minimum") || p.contains("exclusiveMinimum")) << where;
      }
      if (std::isfinite(b.hi)) {
        const char* name = b.hi_open ? "exclusiveMaximum" : "maximum";
        EXPECT_TRUE(p.contains(name) && p.at(name).get<double>() == b.hi) << where << ": " << name << " " << b.hi;
      } else {
        EXPECT_FALSE(p.contains("maximum") || p.contains("exclusiveMaximum")) << where;
      }
    }
    if (row.required) {
      EXPECT_TRUE(schema.contains("required") && schema.at("required").get<std::set<std::string>>().count(row.name))
          << where << " is required";
    } else {
      EXPECT_TRUE(p.contains("default") && p.at("default") == row.default_value) << where << ": default " << row.default_value;
    }
  }
}

// The request examples in the document are requests the parser accepts.
TEST(OpenApiTest, RequestExamplesAreValidRequests) {
  const json& paths = Document().at("paths");
  const json& analysis_examples =
      paths.at("/v1/analyses").at("post").at("requestBody").at("content").at("application/json").at("examples");
  ASSERT_FALSE(analysis_examples.empty());
  for (const auto& [name, example] : analysis_examples.items()) {
    auto parsed = ParseAnalysisRequest(example.at("value").dump(), Limits{});
    EXPECT_TRUE(parsed.has_value()) << name;
  }
  const json& batch_examples =
      paths.at("/v1/batches").at("post").at("requestBody").at("content").at("application/json").at("examples");
  int batch_requests = 0;
  for (const auto& [name, example] : batch_examples.items()) {
    const json& value = example.at("value");
    if (value.contains("base")) {
      EXPECT_TRUE(ValidateAnalysisRequest(value.at("base")).has_value()) << name;
      ++batch_requests;
    }
    for (const json& item : value.value("items", json::array())) {
      EXPECT_TRUE(ValidateAnalysisRequest(item).has_value()) << name;
      ++batch_requests;
    }
  }
  EXPECT_GE(batch_requests, 2) << "both batch forms have an example";
}

}  // namespace
}  // namespace pkbarrier::api
