// The value function of a capture_region result as a NetCDF-4 file with CF-1.8 conventions
// (export_writers.h; api/README.md "Exports" lists the dimensions, variables and attributes).
// Written in memory (nc_create_mem / nc_close_memio, netCDF ≥ 4.6.2; Debian bookworm has
// 4.9.0): no temporary file, for the HTTP route and the CLI alike. The in-memory file keeps
// no creation order, so readers list the variables by name (ncdump: p, psi, request, value,
// x, y); the dimensions keep theirs. Uncompressed: deflate saves a third at most here.
#include <netcdf.h>
#include <netcdf_mem.h>

#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <variant>
#include <vector>

#include "export_writers.h"
#include "pkbarrier/api/errors.h"
#include "pkbarrier/api/version.h"
#include "pkbarrier/capture/capture_region.h"
#include "pkbarrier/capture/vv_capture_region.h"

namespace pkbarrier::api::exports {
namespace {

using nlohmann::json;

// netCDF-C and HDF5 (Debian's serial build) are not thread-safe: one writer at a time.
std::mutex& NetcdfMutex() {
  static std::mutex mutex;
  return mutex;
}

// The sign convention, said once for the value and once for the file.
constexpr char kSignConvention[] =
    "V <= 0 inside the capture set: from such a state the pursuer can force the state into the terminal set "
    "(the P_K contour with the boresight condition, or the circle) within the horizon, whatever the evader does; "
    "V > 0 outside. The zero level set V = 0 is the capture set's boundary (the document's isosurface). "
    "V is in ft, the unit of the target function l (docs/LEVELSET.md).";

// One grid axis of the file: a dimension and its coordinate variable of the same name.
struct Axis {
  const char* name;
  const char* long_name;
  const char* units;
  std::string comment;
  std::vector<double> nodes;
};

Axis MakeAxis(const levelset::Grid& grid, int d, const char* name, const char* long_name, const char* units) {
  Axis a{name, long_name, units, {}, {}};
  const levelset::GridAxis& g = grid.axis(d);
  for (int i = 0; i < g.nodes; ++i) a.nodes.push_back(grid.Coordinate(d, i));
  a.comment = g.boundary == levelset::BoundaryKind::kPeriodic
                  ? "periodic: the nodes are min + i * spacing on [min, min + period), the period " +
                        std::to_string(g.max - g.min) + " " + units + " (the last node is not the first one again)"
                  : "both ends are nodes; beyond them the solver extrapolates (outflow), so values near an edge "
                    "carry that boundary's error";
  return a;
}

std::vector<Axis> PositionHeadingAxes(const levelset::Grid& grid, int first) {
  return {MakeAxis(grid, first, "x", "X: the pursuer's position relative to the evader along the evader's heading "
                                     "(E-body frame, forward), x = p - p_offset_ft", "ft"),
          MakeAxis(grid, first + 1, "y", "Y: the pursuer's position relative to the evader, to the evader's left "
                                         "(E-body frame), y = q", "ft"),
          MakeAxis(grid, first + 2, "psi", "relative heading psi = pursuer heading - evader heading", "rad")};
}

// The open in-memory file: every call checked, the file aborted when one fails.
class NetcdfFile {
 public:
  explicit NetcdfFile(std::size_t initial_bytes) {
    Check(nc_create_mem("values.nc", NC_NETCDF4, initial_bytes, &ncid_), "nc_create_mem");
    open_ = true;
    int old_mode = 0;
    Check(nc_set_fill(ncid_, NC_NOFILL, &old_mode), "nc_set_fill");  // every value is written
  }
  ~NetcdfFile() {
    if (open_) nc_abort(ncid_);
  }
  NetcdfFile(const NetcdfFile&) = delete;
  NetcdfFile& operator=(const NetcdfFile&) = delete;

  int DefineDimension(const std::string& name, std::size_t length) {
    int id = 0;
    Check(nc_def_dim(ncid_, name.c_str(), length, &id), "nc_def_dim " + name);
    return id;
  }
  int DefineVariable(const std::string& name, nc_type type, const std::vector<int>& dims) {
    int id = 0;
    Check(nc_def_var(ncid_, name.c_str(), type, static_cast<int>(dims.size()), dims.empty() ? nullptr : dims.data(), &id),
          "nc_def_var " + name);
    return id;
  }
  void Text(int var, const std::string& name, const std::string& value) {
    Check(nc_put_att_text(ncid_, var, name.c_str(), value.size(), value.c_str()), "nc_put_att_text " + name);
  }
  void Double(int var, const std::string& name, double value) {
    Check(nc_put_att_double(ncid_, var, name.c_str(), NC_DOUBLE, 1, &value), "nc_put_att_double " + name);
  }
  void Doubles(int var, const std::string& name, const std::vector<double>& values) {
    Check(nc_put_att_double(ncid_, var, name.c_str(), NC_DOUBLE, values.size(), values.data()),
          "nc_put_att_double " + name);
  }
  void Int(int var, const std::string& name, int value) {
    Check(nc_put_att_int(ncid_, var, name.c_str(), NC_INT, 1, &value), "nc_put_att_int " + name);
  }
  void EndDefinitions() { Check(nc_enddef(ncid_), "nc_enddef"); }
  void PutDoubles(int var, const std::vector<double>& values) {
    Check(nc_put_var_double(ncid_, var, values.data()), "nc_put_var_double");
  }
  void PutFloats(int var, const std::vector<float>& values) {
    Check(nc_put_var_float(ncid_, var, values.data()), "nc_put_var_float");
  }
  void PutString(int var, const std::string& value) {
    const char* text = value.c_str();
    Check(nc_put_var_string(ncid_, var, &text), "nc_put_var_string");
  }
  // Closes the file and returns its bytes.
  std::string Close() {
    NC_memio memio{};
    open_ = false;  // nc_close_memio releases the file even when it fails
    Check(nc_close_memio(ncid_, &memio), "nc_close_memio");
    std::string bytes(static_cast<const char*>(memio.memory), memio.size);
    std::free(memio.memory);
    return bytes;
  }

 private:
  void Check(int status, const std::string& call) const {
    if (status != NC_NOERR) throw InternalError("writing NetCDF: " + call + ": " + nc_strerror(status));
  }

  int ncid_ = -1;
  bool open_ = false;
};

// The members of a JSON object as global attributes named prefix + key (nested objects
// flattened with '_'): numbers as double (integers as int), booleans as int 0/1, strings as
// text; nulls are left out (a value that does not exist).
void PutFlattened(NetcdfFile& file, const std::string& prefix, const json& object) {
  for (const auto& [key, value] : object.items()) {
    const std::string name = prefix + key;
    if (value.is_object()) {
      PutFlattened(file, name + "_", value);
    } else if (value.is_boolean()) {
      file.Int(NC_GLOBAL, name, value.get<bool>() ? 1 : 0);
    } else if (value.is_number_integer() && value.get<std::int64_t>() >= std::numeric_limits<int>::min() &&
               value.get<std::int64_t>() <= std::numeric_limits<int>::max()) {
      file.Int(NC_GLOBAL, name, static_cast<int>(value.get<std::int64_t>()));
    } else if (value.is_number()) {
      file.Double(NC_GLOBAL, name, value.get<double>());
    } else if (value.is_string()) {
      file.Text(NC_GLOBAL, name, value.get<std::string>());
    } else if (value.is_array()) {
      std::vector<double> numbers;
      for (const json& v : value) {
        if (v.is_number()) numbers.push_back(v.get<double>());
      }
      if (numbers.size() == value.size() && !numbers.empty()) {
        file.Doubles(NC_GLOBAL, name, numbers);
      } else if (!value.empty()) {
        file.Text(NC_GLOBAL, name, value.dump());
      }
    }
  }
}

// The document's member `key` of `object`, or null.
const json& Member(const json& object, const char* key) {
  static const json kNull;
  return object.is_object() && object.contains(key) ? object.at(key) : kNull;
}

void CheckNodes(const json& document_axis, const Axis& axis) {
  const json& nodes = Member(document_axis, "nodes");
  if (!nodes.is_number_integer() || nodes.get<std::size_t>() != axis.nodes.size()) {
    throw InternalError(std::string("the value function's ") + axis.name + " axis has " +
                        std::to_string(axis.nodes.size()) + " nodes, not the document's");
  }
}

}  // namespace

std::string WriteNetcdf(const json& document, const std::string& hash, const ValueFunctionIntermediate& value_function) {
  // The grid and values of the model's value function: (x, y, psi), or (v_p, v_e, x, y, psi).
  std::vector<Axis> axes;
  const std::vector<double>* values = nullptr;
  const json& grid = Member(document, "grid");
  if (const auto* cv = std::get_if<std::shared_ptr<const capture::CaptureRegion>>(&value_function)) {
    axes = PositionHeadingAxes((*cv)->grid, 0);
    values = &(*cv)->values;
    if (Member(document, "model") == "variable_velocity") {
      throw InternalError("a constant-velocity value function for a variable-velocity document");
    }
  } else if (const auto* vv = std::get_if<std::shared_ptr<const capture::VvCaptureRegion>>(&value_function)) {
    const levelset::Grid& g = (*vv)->grid;
    axes = {MakeAxis(g, 0, "v_p", "pursuer speed", "ft s-1"), MakeAxis(g, 1, "v_e", "evader speed", "ft s-1")};
    for (Axis& a : PositionHeadingAxes(g, 2)) axes.push_back(std::move(a));
    values = &(*vv)->values;
    if (Member(document, "model") != "variable_velocity") {
      throw InternalError("a variable-velocity value function for a constant-velocity document");
    }
    CheckNodes(Member(grid, "pursuer_speed_ft_s"), axes[0]);
    CheckNodes(Member(grid, "evader_speed_ft_s"), axes[1]);
  } else {
    throw InternalError("no value function to write");
  }
  const std::size_t first = axes.size() - 3;
  CheckNodes(Member(grid, "x_ft"), axes[first]);
  CheckNodes(Member(grid, "y_ft"), axes[first + 1]);
  CheckNodes(Member(grid, "psi_rad"), axes[first + 2]);
  std::size_t size = 1;
  for (const Axis& a : axes) size *= a.nodes.size();
  if (values->size() != size) throw InternalError("the value function's values do not fill its grid");
  // float32, as the document's values (base64_float32_le): the same conversion, bit for bit.
  std::vector<float> value32(values->size());
  for (std::size_t i = 0; i < values->size(); ++i) value32[i] = static_cast<float>((*values)[i]);
  const double p_offset_ft = Member(grid, "p_offset_ft").is_number() ? Member(grid, "p_offset_ft").get<double>() : 0.0;
  std::vector<double> p(axes[first].nodes);
  for (double& v : p) v += p_offset_ft;
  const std::string request = Member(document, "request").dump();

  std::lock_guard<std::mutex> lock(NetcdfMutex());
  NetcdfFile file(value32.size() * sizeof(float) + (p.size() * 2 + 4096) * sizeof(double) + request.size() + 65536);
  // Global attributes: CF's, then what pkbarrier computed and for which request.
  file.Text(NC_GLOBAL, "Conventions", "CF-1.8");
  file.Text(NC_GLOBAL, "title", "pkbarrier capture region: the level-set value function V");
  file.Text(NC_GLOBAL, "source", std::string("pkbarrier ") + kCodeVersion +
                                     ", the level-set solver of the pursuit-evasion game's capture set (Hamilton-Jacobi-"
                                     "Isaacs reach set, docs/LEVELSET.md)");
  file.Text(NC_GLOBAL, "references", "api/README.md (capture_region, Exports); docs/LEVELSET.md");
  file.Text(NC_GLOBAL, "comment", kSignConvention);
  file.Text(NC_GLOBAL, "pkbarrier_version", kCodeVersion);
  file.Text(NC_GLOBAL, "schema_version", kSchemaVersion);
  file.Text(NC_GLOBAL, "result_hash", hash);
  file.Text(NC_GLOBAL, "kind", "capture_region");
  file.Text(NC_GLOBAL, "model", Member(document, "model").is_string() ? Member(document, "model").get<std::string>()
                                                                      : "constant_velocity");
  if (Member(document, "status").is_string()) file.Text(NC_GLOBAL, "status", Member(document, "status").get<std::string>());
  if (Member(document, "message").is_string()) file.Text(NC_GLOBAL, "message", Member(document, "message").get<std::string>());
  // The game (the document's level-set game block: speeds, turn rates, the target), the
  // solve's time and the grid's offset.
  PutFlattened(file, "", Member(document, "game"));
  PutFlattened(file, "", Member(document, "time"));
  file.Double(NC_GLOBAL, "p_offset_ft", p_offset_ft);
  if (Member(document, "slice_speeds").is_object()) {
    json speeds = Member(document, "slice_speeds");
    speeds.erase("note");
    PutFlattened(file, "slice_speed_", speeds);
  }

  std::vector<int> dims;
  std::vector<int> coordinate_vars;
  for (const Axis& a : axes) {
    const int dim = file.DefineDimension(a.name, a.nodes.size());
    dims.push_back(dim);
    const int var = file.DefineVariable(a.name, NC_DOUBLE, {dim});
    coordinate_vars.push_back(var);
    file.Text(var, "long_name", a.long_name);
    file.Text(var, "units", a.units);
    file.Text(var, "comment", a.comment);
  }
  const int p_var = file.DefineVariable("p", NC_DOUBLE, {dims[first]});
  file.Text(p_var, "long_name", "p: the thesis's coordinate along the evader's heading, p = x + p_offset_ft (the axis "
                                "of the document's isosurface and slices)");
  file.Text(p_var, "units", "ft");
  const int value_var = file.DefineVariable("value", NC_FLOAT, dims);
  file.Text(value_var, "long_name", "level-set value function V of the capture region");
  file.Text(value_var, "units", "ft");
  file.Text(value_var, "coordinates", "p");
  file.Text(value_var, "comment", std::string(kSignConvention) +
                                      " float32: the same numbers as the result document's values "
                                      "(output.values base64_float32).");
  const int request_var = file.DefineVariable("request", NC_STRING, {});
  file.Text(request_var, "long_name", "the canonical request of this result (JSON, every default filled: api/README.md)");
  file.EndDefinitions();

  for (std::size_t i = 0; i < axes.size(); ++i) file.PutDoubles(coordinate_vars[i], axes[i].nodes);
  file.PutDoubles(p_var, p);
  file.PutFloats(value_var, value32);
  file.PutString(request_var, request);
  return file.Close();
}

}  // namespace pkbarrier::api::exports
