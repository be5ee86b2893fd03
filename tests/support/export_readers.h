// Readers of the export files (api/exports.h) for the tests: a NetCDF file read back with
// the netCDF C API (from memory), our own PLY and VTK output parsed by hand, the document's
// base64 float32 values decoded, and `ncdump -h` run on a file. Header-only: a test target
// that includes it links PkgConfig::NETCDF.
#ifndef PKBARRIER_TESTS_SUPPORT_EXPORT_READERS_H_
#define PKBARRIER_TESTS_SUPPORT_EXPORT_READERS_H_

#include <netcdf.h>
#include <netcdf_mem.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/float32_values.h"

namespace pkbarrier::testing {

// What a value-function file holds, read through the netCDF C API.
struct NetcdfContents {
  std::string format;                               // "netCDF-4" for NC_FORMAT_NETCDF4
  std::map<std::string, std::size_t> dimensions;    // name → length
  std::vector<std::string> value_dimensions;        // the `value` variable's, in order
  std::vector<float> values;                        // `value`, row-major
  std::map<std::string, std::vector<double>> coordinates;  // each 1-D double variable
  std::map<std::string, std::map<std::string, std::string>> variable_text;  // variable → text attributes
  std::map<std::string, std::string> global_text;
  std::map<std::string, std::vector<double>> global_numbers;  // numeric global attributes, as double
  std::string request;                              // the `request` string variable
};

inline void NcCheck(int status, const char* what) {
  if (status != NC_NOERR) throw std::runtime_error(std::string(what) + ": " + nc_strerror(status));
}

inline std::map<std::string, std::string> NcTextAttributes(int ncid, int var, std::map<std::string, std::vector<double>>* numbers) {
  std::map<std::string, std::string> text;
  int natts = 0;
  NcCheck(nc_inq_varnatts(ncid, var, &natts), "nc_inq_varnatts");
  for (int a = 0; a < natts; ++a) {
    char name[NC_MAX_NAME + 1] = {0};
    NcCheck(nc_inq_attname(ncid, var, a, name), "nc_inq_attname");
    nc_type type = NC_NAT;
    std::size_t len = 0;
    NcCheck(nc_inq_att(ncid, var, name, &type, &len), "nc_inq_att");
    if (type == NC_CHAR) {
      std::string value(len, '\0');
      if (len > 0) NcCheck(nc_get_att_text(ncid, var, name, value.data()), "nc_get_att_text");
      text[name] = value;
    } else if (numbers) {
      std::vector<double> value(len);
      NcCheck(nc_get_att_double(ncid, var, name, value.data()), "nc_get_att_double");
      (*numbers)[name] = value;
    }
  }
  return text;
}

// Reads `bytes` (a NetCDF file) in memory. Throws std::runtime_error when it does not open
// or lacks the `value` variable.
inline NetcdfContents ReadNetcdf(const std::string& bytes) {
  std::vector<char> buffer(bytes.begin(), bytes.end());
  int ncid = -1;
  NcCheck(nc_open_mem("values.nc", NC_NOWRITE, buffer.size(), buffer.data(), &ncid), "nc_open_mem");
  NetcdfContents c;
  try {
    int format = 0;
    NcCheck(nc_inq_format(ncid, &format), "nc_inq_format");
    c.format = format == NC_FORMAT_NETCDF4 ? "netCDF-4" : "other (" + std::to_string(format) + ")";
    int ndims = 0, nvars = 0;
    NcCheck(nc_inq_ndims(ncid, &ndims), "nc_inq_ndims");
    for (int d = 0; d < ndims; ++d) {
      char name[NC_MAX_NAME + 1] = {0};
      std::size_t len = 0;
      NcCheck(nc_inq_dim(ncid, d, name, &len), "nc_inq_dim");
      c.dimensions[name] = len;
    }
    c.global_text = NcTextAttributes(ncid, NC_GLOBAL, &c.global_numbers);
    NcCheck(nc_inq_nvars(ncid, &nvars), "nc_inq_nvars");
    for (int v = 0; v < nvars; ++v) {
      char name[NC_MAX_NAME + 1] = {0};
      nc_type type = NC_NAT;
      int vdims = 0;
      int dimids[NC_MAX_VAR_DIMS] = {0};
      NcCheck(nc_inq_var(ncid, v, name, &type, &vdims, dimids, nullptr), "nc_inq_var");
      c.variable_text[name] = NcTextAttributes(ncid, v, nullptr);
      std::size_t size = 1;
      std::vector<std::string> dim_names;
      for (int k = 0; k < vdims; ++k) {
        char dim[NC_MAX_NAME + 1] = {0};
        std::size_t len = 0;
        NcCheck(nc_inq_dim(ncid, dimids[k], dim, &len), "nc_inq_dim");
        dim_names.push_back(dim);
        size *= len;
      }
      if (std::string(name) == "value") {
        if (type != NC_FLOAT) throw std::runtime_error("value is not float32");
        c.value_dimensions = dim_names;
        c.values.resize(size);
        NcCheck(nc_get_var_float(ncid, v, c.values.data()), "nc_get_var_float value");
      } else if (type == NC_DOUBLE && vdims == 1) {
        std::vector<double> values(size);
        NcCheck(nc_get_var_double(ncid, v, values.data()), "nc_get_var_double");
        c.coordinates[name] = values;
      } else if (type == NC_STRING && vdims == 0 && std::string(name) == "request") {
        char* text = nullptr;
        NcCheck(nc_get_var_string(ncid, v, &text), "nc_get_var_string");
        c.request = text ? text : "";
        nc_free_string(1, &text);
      }
    }
  } catch (...) {
    nc_close(ncid);
    throw;
  }
  NcCheck(nc_close(ncid), "nc_close");
  if (c.value_dimensions.empty()) throw std::runtime_error("no value variable");
  return c;
}

// A triangle mesh parsed from a PLY or VTK file.
struct ParsedMesh {
  std::vector<std::array<double, 3>> vertices;
  std::vector<std::array<long, 3>> triangles;
  std::vector<std::string> header;  // PLY's header lines, VTK's first four lines
};

// Our binary little-endian PLY (vertex: 3 × double; face: uchar count + int indices).
inline ParsedMesh ParsePly(const std::string& bytes) {
  ParsedMesh mesh;
  std::size_t pos = 0;
  std::size_t vertices = 0, faces = 0;
  for (;;) {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) throw std::runtime_error("PLY header has no end_header");
    const std::string line = bytes.substr(pos, end - pos);
    pos = end + 1;
    mesh.header.push_back(line);
    std::istringstream words(line);
    std::string word, element;
    words >> word;
    if (word == "element") {
      std::size_t n = 0;
      words >> element >> n;
      (element == "vertex" ? vertices : faces) = n;
    }
    if (line == "end_header") break;
  }
  auto read_bytes = [&](std::size_t n) {
    if (pos + n > bytes.size()) throw std::runtime_error("PLY body shorter than its header says");
    std::uint64_t u = 0;
    for (std::size_t b = 0; b < n; ++b) u |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[pos + b])) << (8 * b);
    pos += n;
    return u;
  };
  for (std::size_t i = 0; i < vertices; ++i) {
    std::array<double, 3> v{};
    for (double& c : v) {
      const std::uint64_t u = read_bytes(8);
      std::memcpy(&c, &u, 8);
    }
    mesh.vertices.push_back(v);
  }
  for (std::size_t i = 0; i < faces; ++i) {
    if (read_bytes(1) != 3) throw std::runtime_error("a PLY face is not a triangle");
    std::array<long, 3> t{};
    for (long& k : t) k = static_cast<std::int32_t>(static_cast<std::uint32_t>(read_bytes(4)));
    mesh.triangles.push_back(t);
  }
  if (pos != bytes.size()) throw std::runtime_error("PLY body longer than its header says");
  return mesh;
}

// Our legacy VTK ASCII POLYDATA (POINTS n double, POLYGONS m 4m).
inline ParsedMesh ParseVtk(const std::string& text) {
  ParsedMesh mesh;
  std::istringstream in(text);
  for (int i = 0; i < 4; ++i) {
    std::string line;
    if (!std::getline(in, line)) throw std::runtime_error("VTK header is short");
    mesh.header.push_back(line);
  }
  std::string word, type;
  std::size_t n = 0, m = 0, size = 0;
  in >> word >> n >> type;
  if (word != "POINTS" || type != "double") throw std::runtime_error("no POINTS n double");
  for (std::size_t i = 0; i < n; ++i) {
    std::array<double, 3> v{};
    in >> v[0] >> v[1] >> v[2];
    mesh.vertices.push_back(v);
  }
  in >> word >> m >> size;
  if (word != "POLYGONS" || size != 4 * m) throw std::runtime_error("no POLYGONS m 4m");
  for (std::size_t i = 0; i < m; ++i) {
    int count = 0;
    std::array<long, 3> t{};
    in >> count >> t[0] >> t[1] >> t[2];
    if (count != 3) throw std::runtime_error("a VTK polygon is not a triangle");
    mesh.triangles.push_back(t);
  }
  if (!in) throw std::runtime_error("VTK body shorter than its counts say");
  in >> word;
  if (in) throw std::runtime_error("VTK text after the polygons");
  return mesh;
}

// The output of `command` (stdout and stderr), and its exit status in *status.
inline std::string RunCommand(const std::string& command, int* status) {
  std::string out;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) {
    *status = -1;
    return out;
  }
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  *status = ::pclose(pipe);
  return out;
}

// Whether `program` is on PATH.
inline bool OnPath(const std::string& program) {
  int status = 0;
  RunCommand("command -v " + program + " >/dev/null", &status);
  return status == 0;
}

}  // namespace pkbarrier::testing

#endif  // PKBARRIER_TESTS_SUPPORT_EXPORT_READERS_H_
