// The intermediates' binary form (intermediate_codec.h).
//
// One field list per type, shared by the writer and the reader: each `...Fields(a, v)`
// template names the fields of one struct once, in their stored order, and is called with
// a Writer (v const) or a Reader (v mutable), so encoding and decoding cannot disagree
// about a field. Types that are built by a constructor (Grid, AircraftModel, VvPlayer,
// VvGame, VvCaptureRegion) have a Write/Read pair that stores what the constructor takes.
#include "pkbarrier/api/intermediate_codec.h"

#include <cstring>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

#include "pkbarrier/api/digest.h"

namespace pkbarrier::api {
namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the intermediates' blobs are little-endian: a big-endian host needs byte swaps here");

constexpr char kMagic[4] = {'P', 'K', 'B', 'I'};
constexpr std::size_t kDigestChars = 64;
constexpr std::size_t kHeaderBytes = sizeof(kMagic) + sizeof(std::uint32_t) + sizeof(std::uint64_t) + kDigestChars;

// The payload's sections, one per slot and core type.
enum class Section : std::uint8_t {
  kEndPoints = 1,
  kCvDispersal = 2,
  kVvDispersal = 3,
  kCvValueFunction = 4,
  kVvValueFunction = 5,
};

// A blob that fails a check; caught at DecodeIntermediates's top.
struct DecodeError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// (`long`, the steps counts, is std::int64_t on the LP64 hosts the static_assert below
// also implies.)
static_assert(std::is_same_v<long, std::int64_t>, "the steps counts (long) are stored as i64");

// Appends fields to a byte string. Arithmetic values as their little-endian bytes (double:
// its IEEE-754 bits), enums as their underlying value in an i64, strings and vectors as a
// u64 count and their elements.
class Writer {
 public:
  static constexpr bool kReading = false;
  explicit Writer(std::string* out) : out_(*out) {}

  void Raw(const void* data, std::size_t bytes) {
    if (bytes != 0) out_.append(static_cast<const char*>(data), bytes);  // an empty vector's data() may be null
  }
  void operator()(double v) { Raw(&v, sizeof v); }
  void operator()(int v) { operator()(static_cast<std::int64_t>(v)); }
  void operator()(std::int64_t v) { Raw(&v, sizeof v); }
  void Count(std::size_t n) {
    const std::uint64_t v = n;
    Raw(&v, sizeof v);
  }
  void operator()(bool v) {
    const std::uint8_t b = v ? 1 : 0;
    Raw(&b, 1);
  }
  void operator()(const std::string& s) {
    Count(s.size());
    Raw(s.data(), s.size());
  }
  template <int N>
  void operator()(const Eigen::Matrix<double, N, 1>& v) {
    Raw(v.data(), sizeof(double) * N);
  }
  void operator()(const std::vector<double>& v) {
    Count(v.size());
    Raw(v.data(), v.size() * sizeof(double));
  }
  // `last`: the enum's last enumerator (the reader's range check).
  template <class E>
  void Enum(const E& e, E /*last*/) {
    operator()(static_cast<std::int64_t>(e));
  }
  // Elements by `fields(a, element)`; `min_bytes` is what the reader checks per element.
  template <class T, class F>
  void Sequence(const std::vector<T>& v, std::size_t /*min_bytes*/, F fields) {
    Count(v.size());
    for (const T& element : v) fields(*this, element);
  }

 private:
  std::string& out_;
};

// Reads the fields a Writer wrote, checking each against the bytes left.
class Reader {
 public:
  static constexpr bool kReading = true;
  explicit Reader(std::string_view in) : in_(in) {}

  std::size_t Left() const { return in_.size() - pos_; }
  void Raw(void* data, std::size_t bytes) {
    if (bytes > Left()) throw DecodeError("truncated at byte " + std::to_string(pos_));
    if (bytes == 0) return;  // an empty vector's data() may be null: no memcpy
    std::memcpy(data, in_.data() + pos_, bytes);
    pos_ += bytes;
  }
  void operator()(double& v) { Raw(&v, sizeof v); }
  void operator()(std::int64_t& v) { Raw(&v, sizeof v); }
  void operator()(int& v) {
    std::int64_t w = 0;
    operator()(w);
    if (w < std::numeric_limits<int>::min() || w > std::numeric_limits<int>::max()) {
      throw DecodeError("an int field holds " + std::to_string(w) + ", outside int's range");
    }
    v = static_cast<int>(w);
  }
  // A count of elements that take at least `element_bytes` each: never more than the
  // bytes left allow.
  std::size_t Count(std::size_t element_bytes) {
    std::uint64_t n = 0;
    Raw(&n, sizeof n);
    if (element_bytes != 0 && n > Left() / element_bytes) {
      throw DecodeError("a count of " + std::to_string(n) + " elements exceeds the " + std::to_string(Left()) +
                        " bytes left");
    }
    return static_cast<std::size_t>(n);
  }
  void operator()(bool& v) {
    std::uint8_t b = 0;
    Raw(&b, 1);
    if (b > 1) throw DecodeError("a flag holds " + std::to_string(b) + ", not 0 or 1");
    v = b == 1;
  }
  void operator()(std::string& s) {
    s.resize(Count(1));
    Raw(s.data(), s.size());
  }
  template <int N>
  void operator()(Eigen::Matrix<double, N, 1>& v) {
    Raw(v.data(), sizeof(double) * N);
  }
  void operator()(std::vector<double>& v) {
    v.resize(Count(sizeof(double)));
    Raw(v.data(), v.size() * sizeof(double));
  }
  template <class E>
  void Enum(E& e, E last) {
    std::int64_t w = 0;
    operator()(w);
    if (w < 0 || w > static_cast<std::int64_t>(last)) {
      throw DecodeError("an enum field holds " + std::to_string(w) + ", outside 0.." +
                        std::to_string(static_cast<std::int64_t>(last)));
    }
    e = static_cast<E>(w);
  }
  template <class T, class F>
  void Sequence(std::vector<T>& v, std::size_t min_bytes, F fields) {
    v.assign(Count(min_bytes), T{});
    for (T& element : v) fields(*this, element);
  }
  void ExpectEnd() const {
    if (Left() != 0) throw DecodeError(std::to_string(Left()) + " bytes left after the last section");
  }

 private:
  std::string_view in_;
  std::size_t pos_ = 0;
};

// --- field lists (T is the struct, const when writing) ---

template <class A, class T>
void StatusFields(A& a, T& v) {
  a.Enum(v.status, Status::kCancelled);
  a(v.message);
}

template <class A, class T>
void ControlsFields(A& a, T& v) {
  a(v.pursuer);
  a(v.evader);
}

template <class A, class T>
void ForwardCheckFields(A& a, T& v) {
  a(v.pk_rate_per_s);
  a(v.pk_gain);
  a(v.time_to_locus_s);
  a(v.boresight_holdable);
  a(v.pk_increases);
}

template <class A, class T>
void EndPointFields(A& a, T& v) {
  a(v.nu);
  a.Enum(v.half_plane, HalfPlane::kLower);
  a(v.branch);
  a(v.theta_rad);
  a(v.x);
  a(v.lambda);
  a(v.hamiltonian_residual);
  ControlsFields(a, v.controls);
  a(v.inside_envelope);
  ForwardCheckFields(a, v.forward);
  a(v.spurious);
}
constexpr std::size_t kEndPointMinBytes = 8 * 14;

template <class A, class T>
void EnvelopeFields(A& a, T& v) {
  a(v.defined);
  a(v.theta_min_rad);
  a(v.theta_max_rad);
}

template <class A, class T>
void EndPointSetFields(A& a, T& v) {
  StatusFields(a, v);
  a.Sequence(v.points, kEndPointMinBytes, [](auto& b, auto& p) { EndPointFields(b, p); });
  a(v.nus_without_root);
  EnvelopeFields(a, v.upper_envelope);
  EnvelopeFields(a, v.lower_envelope);
}

template <class A, class T>
void EBodyCostateFields(A& a, T& v) {
  a(v.lambda_p);
  a(v.lambda_q);
  a(v.lambda_psi);
  a(v.lambda_rotation);
}

template <class A, class T>
void EBodyFields(A& a, T& v) {
  if constexpr (std::is_same_v<std::remove_const_t<T>, VvEBodyCostate>) {
    EBodyCostateFields(a, v.position_heading);
    a(v.lambda_pursuer_speed);
    a(v.lambda_evader_speed);
  } else {
    EBodyCostateFields(a, v);
  }
}

// A trajectory point's model fields: CV the arc's controls, VV the controls with their
// arcs and the Mach numbers.
template <class A, class T>
void PointModelFields(A& a, T& v) {
  if constexpr (std::is_base_of_v<VvPointFields, std::remove_const_t<T>>) {
    ControlsFields(a, v.controls);
    a.Enum(v.controls.pursuer_arc, VvControlArc::kSingular);
    a.Enum(v.controls.evader_arc, VvControlArc::kSingular);
    a(v.pursuer_mach);
    a(v.evader_mach);
  } else {
    static_assert(std::is_base_of_v<CvPointFields, std::remove_const_t<T>>);
    a(v.u_p);
    a(v.u_e);
  }
}

template <class A, class T>
void TrajectoryPointFields(A& a, T& v) {
  a(v.t_s);
  a(v.x);
  a(v.lambda);
  a(v.p_ft);
  a(v.q_ft);
  a(v.relative_heading_rad);
  a(v.hamiltonian);
  PointModelFields(a, v);
}
constexpr std::size_t kPointMinBytes = 8 * 15;

template <class A, class T>
void TrajectoryFields(A& a, T& v) {
  StatusFields(a, v);
  a.Enum(v.termination, Termination::kCancelled);
  a.Sequence(v.samples, kPointMinBytes, [](auto& b, auto& p) { TrajectoryPointFields(b, p); });
  a.Sequence(v.events, kPointMinBytes + 16, [](auto& b, auto& e) {
    b.Enum(e.kind, EventKind::kSingularArcExit);
    TrajectoryPointFields(b, e.point);
    b(e.crossing_index);
  });
  a(v.max_abs_hamiltonian);
  a(v.max_abs_rotation_invariant);
  a(v.steps);
  if constexpr (std::is_base_of_v<VvTrajectoryExtras, std::remove_const_t<T>>) {
    a(v.max_interior_control_residual);
    a(v.min_pursuer_speed_ft_s);
    a(v.max_pursuer_speed_ft_s);
    a(v.min_evader_speed_ft_s);
    a(v.max_evader_speed_ft_s);
  }
}

// The fields BasicDispersalResult gives both models.
template <class A, class T>
void BasicDispersalFields(A& a, T& v) {
  StatusFields(a, v);
  EndPointFields(a, v.end_point);
  a(v.lambda_t0);
  a(v.lambda_t0_mirror);
  EBodyFields(a, v.lambda_t0_ebody);
  EBodyFields(a, v.lambda_t0_ebody_mirror);
  TrajectoryFields(a, v.trajectory);
  TrajectoryFields(a, v.mirror);
  a(v.trajectories_integrated);
}

template <class A, class T>
void SingularArcCandidateFields(A& a, T& v) {
  a(v.nu);
  a(v.branch);
  a(v.theta_rad);
  a(v.enter_time_s);
  a(v.x_enter);
  a(v.lambda_enter);
  a(v.lambda3_residual);
  a(v.kelley_cosine);
  a(v.kelley_ok);
  a(v.end_point_spurious);
}

template <class A, class T>
void CvDispersalFields(A& a, T& v) {
  BasicDispersalFields(a, v);
  a.Sequence(v.candidates, 8 * 14, [](auto& b, auto& c) { SingularArcCandidateFields(b, c); });
  SingularArcCandidateFields(a, v.arc);
  a(v.dwell_s);
  a(v.exit_sign);
  a(v.x_ds.t0_s);
  a(v.x_ds.p_ft);
  a(v.x_ds.q_ft);
  a(v.x_ds.relative_heading_rad);
  a(v.x_ds.x);
}

template <class A, class T>
void VvDispersalFields(A& a, T& v) {
  BasicDispersalFields(a, v);
  a.Enum(v.method, VvDispersalMethod::kNuSearch);
  CvDispersalFields(a, v.singular_arc);
  a.Sequence(v.candidates, 8 * 6 + 1, [](auto& b, auto& c) {  // six 8-byte fields and a flag
    b(c.nu);
    b(c.branch);
    b(c.theta_rad);
    b(c.t0_s);
    b(c.p_ft);
    b(c.relative_heading_rad);
    b(c.end_point_spurious);
  });
  a(v.nu);
  a(v.t0_s);
  a(v.p_ft);
  a(v.q_ft);
  a(v.relative_heading_rad);
  a(v.x_ds);
}

template <class A, class T>
void ContourFields(A& a, T& v) {
  a(v.model.offset_ft);
  a(v.model.eccentricity_k);
  a(v.model.zero_contour_semi_minor_ft);
  a(v.semi_minor_ft);
}

template <class A, class T>
void CaptureTargetFields(A& a, T& v) {
  a.Enum(v.shape, capture::TargetShape::kCircle);
  ContourFields(a, v.contour);
  a(v.boresight_tolerance_rad);
  a(v.angle_scale_ft);
  a(v.radius_ft);
}

template <class A, class T>
void LevelSetSummaryFields(A& a, T& v) {
  StatusFields(a, v);
  a.Enum(v.termination, levelset::Termination::kCflFailure);
  a(v.t_reached);
  a(v.converged);
  a(v.converged_at);
  a(v.steps);
}

template <class A, class T>
void GridAxisFields(A& a, T& v) {
  a(v.min);
  a(v.max);
  a(v.nodes);
  a.Enum(v.boundary, levelset::BoundaryKind::kExtrapolate);
}

template <class A, class T>
void AircraftParametersFields(A& a, T& v) {
  a(v.weight_lb);
  a(v.wing_area_ft2);
  a(v.cd0);
  a(v.k1);
  a(v.k2);
  a(v.thrust_a_lb);
  a(v.thrust_b_lb_per_ft);
  a(v.thrust_c_lb_per_ft_s);
  a(v.lift_n0);
  a(v.lift_slope_per_ft_s);
  a(v.lift_slope_altitude_per_kft);
  a(v.lift_reference_speed_ft_s);
  a(v.pilot_load_limit);
  a(v.max_mach);
}

template <class A, class T>
void TurnLimitFields(A& a, T& v) {
  a.Enum(v.kind, TurnLimit::Kind::kTurnRate);
  a(v.value);
}

template <class A, class T>
void CvGameParametersFields(A& a, T& v) {
  a(v.pursuer_speed);
  a(v.evader_speed);
  a(v.pursuer_max_turn);
  a(v.evader_max_turn);
}

// --- the constructed types ---

void WriteGrid(Writer& w, const levelset::Grid& grid) {
  w.Count(static_cast<std::size_t>(grid.dims()));
  for (int d = 0; d < grid.dims(); ++d) GridAxisFields(w, grid.axis(d));
}

levelset::Grid ReadGrid(Reader& r) {
  std::vector<levelset::GridAxis> axes(r.Count(8 * 4));
  if (axes.empty() || axes.size() > static_cast<std::size_t>(levelset::Grid::kMaxDims)) {
    throw DecodeError("a grid has " + std::to_string(axes.size()) + " axes, not 1.." +
                      std::to_string(levelset::Grid::kMaxDims));
  }
  for (levelset::GridAxis& axis : axes) {
    GridAxisFields(r, axis);
    std::string error;
    if (!axis.IsValid(&error)) throw DecodeError("a grid axis is invalid: " + error);
  }
  try {
    return levelset::Grid(std::move(axes));
  } catch (const std::invalid_argument& e) {  // e.g. more nodes than a grid may have
    throw DecodeError(std::string("a grid is invalid: ") + e.what());
  }
}

// The values and the solve's summary of a value function on `grid`.
template <class A, class Region>
void ValueFields(A& a, Region& region) {
  a(region.values);
  if constexpr (A::kReading) {
    if (region.values.size() != region.grid.size()) {
      throw DecodeError("a value function holds " + std::to_string(region.values.size()) + " values on a grid of " +
                        std::to_string(region.grid.size()) + " nodes");
    }
  }
  LevelSetSummaryFields(a, region.summary);
}

void WriteCvRegion(Writer& w, const capture::CaptureRegion& region) {
  CvGameParametersFields(w, region.game);
  CaptureTargetFields(w, region.target);
  WriteGrid(w, region.grid);
  ValueFields(w, region);
}

capture::CaptureRegion ReadCvRegion(Reader& r) {
  capture::CaptureRegion region;
  CvGameParametersFields(r, region.game);
  CaptureTargetFields(r, region.target);
  region.grid = ReadGrid(r);
  ValueFields(r, region);
  return region;
}

void WritePlayer(Writer& w, const VvPlayer& player) {
  AircraftParametersFields(w, player.aircraft().parameters());
  w(player.aircraft().altitude_ft());
  TurnLimitFields(w, player.turn_limit());
}

VvPlayer ReadPlayer(Reader& r) {
  AircraftParameters parameters;
  AircraftParametersFields(r, parameters);
  double altitude_ft = 0.0;
  r(altitude_ft);
  TurnLimit turn_limit;
  TurnLimitFields(r, turn_limit);
  try {
    return VvPlayer(AircraftModel(parameters, altitude_ft), turn_limit);
  } catch (const std::invalid_argument& e) {
    throw DecodeError(std::string("an aircraft is invalid: ") + e.what());
  }
}

template <class A, class T>
void VvGameScalarFields(A& a, T& game) {
  a(game.pursuer_speed_tf_ft_s);
  a(game.evader_speed_tf_ft_s);
  a(game.gravity_ft_s2);
  ContourFields(a, game.target);
}

void WriteVvRegion(Writer& w, const capture::VvCaptureRegion& region) {
  WritePlayer(w, region.game.pursuer);
  WritePlayer(w, region.game.evader);
  VvGameScalarFields(w, region.game);
  CaptureTargetFields(w, region.target);
  WriteGrid(w, region.grid);
  ValueFields(w, region);
}

capture::VvCaptureRegion ReadVvRegion(Reader& r) {
  VvPlayer pursuer = ReadPlayer(r);
  VvPlayer evader = ReadPlayer(r);
  VvGame game(pursuer, evader);
  VvGameScalarFields(r, game);
  capture::CaptureTarget target;
  CaptureTargetFields(r, target);
  capture::VvCaptureRegion region(game, target, ReadGrid(r));
  ValueFields(r, region);
  return region;
}

// --- sections ---

void WriteSection(Writer& w, Section section) {
  const auto tag = static_cast<std::uint8_t>(section);
  w.Raw(&tag, 1);
}

std::string EncodePayload(const AnalysisIntermediates& in) {
  std::string payload;
  Writer w(&payload);
  if (in.end_points) {
    WriteSection(w, Section::kEndPoints);
    EndPointSetFields(w, *in.end_points);
  }
  if (const auto* d = std::get_if<std::shared_ptr<const DispersalResult>>(&in.dispersal)) {
    WriteSection(w, Section::kCvDispersal);
    CvDispersalFields(w, **d);
  } else if (const auto* vd = std::get_if<std::shared_ptr<const VvDispersalResult>>(&in.dispersal)) {
    WriteSection(w, Section::kVvDispersal);
    VvDispersalFields(w, **vd);
  }
  if (const auto* c = std::get_if<std::shared_ptr<const capture::CaptureRegion>>(&in.value_function)) {
    WriteSection(w, Section::kCvValueFunction);
    WriteCvRegion(w, **c);
  } else if (const auto* vc = std::get_if<std::shared_ptr<const capture::VvCaptureRegion>>(&in.value_function)) {
    WriteSection(w, Section::kVvValueFunction);
    WriteVvRegion(w, **vc);
  }
  return payload;
}

AnalysisIntermediates DecodePayload(std::string_view payload) {
  Reader r(payload);
  AnalysisIntermediates out;
  while (r.Left() != 0) {
    std::uint8_t tag = 0;
    r.Raw(&tag, 1);
    const auto section = static_cast<Section>(tag);
    const auto once = [&](IntermediateSlot slot) {
      if (out.Has(slot)) throw DecodeError("the slot of section " + std::to_string(tag) + " appears twice");
    };
    switch (section) {
      case Section::kEndPoints: {
        once(IntermediateSlot::kEndPoints);
        auto set = std::make_shared<EndPointSet>();
        EndPointSetFields(r, *set);
        out.end_points = std::move(set);
        break;
      }
      case Section::kCvDispersal: {
        once(IntermediateSlot::kDispersal);
        auto result = std::make_shared<DispersalResult>();
        CvDispersalFields(r, *result);
        out.dispersal = std::shared_ptr<const DispersalResult>(std::move(result));
        break;
      }
      case Section::kVvDispersal: {
        once(IntermediateSlot::kDispersal);
        auto result = std::make_shared<VvDispersalResult>();
        VvDispersalFields(r, *result);
        out.dispersal = std::shared_ptr<const VvDispersalResult>(std::move(result));
        break;
      }
      case Section::kCvValueFunction:
        once(IntermediateSlot::kValueFunction);
        out.value_function = std::make_shared<const capture::CaptureRegion>(ReadCvRegion(r));
        break;
      case Section::kVvValueFunction:
        once(IntermediateSlot::kValueFunction);
        out.value_function = std::make_shared<const capture::VvCaptureRegion>(ReadVvRegion(r));
        break;
      default: throw DecodeError("unknown section tag " + std::to_string(tag));
    }
  }
  r.ExpectEnd();
  return out;
}

}  // namespace

std::string EncodeIntermediates(const AnalysisIntermediates& intermediates) {
  const std::string payload = EncodePayload(intermediates);
  std::string blob;
  blob.reserve(kHeaderBytes + payload.size());
  Writer w(&blob);
  w.Raw(kMagic, sizeof kMagic);
  const std::uint32_t version = kIntermediateFormatVersion;
  w.Raw(&version, sizeof version);
  w.Count(payload.size());
  const std::string digest = Sha256Hex(payload);
  w.Raw(digest.data(), digest.size());
  w.Raw(payload.data(), payload.size());
  return blob;
}

bool DecodeIntermediates(std::string_view blob, AnalysisIntermediates* out, std::string* error) {
  try {
    if (blob.size() < kHeaderBytes) throw DecodeError("shorter than the header");
    Reader header(blob.substr(0, kHeaderBytes));
    char magic[sizeof kMagic];
    header.Raw(magic, sizeof magic);
    if (std::memcmp(magic, kMagic, sizeof kMagic) != 0) throw DecodeError("not an intermediates blob (magic)");
    std::uint32_t version = 0;
    header.Raw(&version, sizeof version);
    if (version != kIntermediateFormatVersion) {
      throw DecodeError("format version " + std::to_string(version) + ", this build reads " +
                        std::to_string(kIntermediateFormatVersion));
    }
    std::uint64_t length = 0;
    header.Raw(&length, sizeof length);
    if (length != blob.size() - kHeaderBytes) {
      throw DecodeError("the header gives a payload of " + std::to_string(length) + " bytes, the blob holds " +
                        std::to_string(blob.size() - kHeaderBytes));
    }
    const std::string_view digest = blob.substr(kHeaderBytes - kDigestChars, kDigestChars);
    const std::string_view payload = blob.substr(kHeaderBytes);
    if (Sha256Hex(payload) != digest) throw DecodeError("the payload's SHA-256 does not match the header's");
    *out = DecodePayload(payload);
    return true;
  } catch (const DecodeError& e) {
    if (error) *error = e.what();
    return false;
  } catch (const std::exception& e) {
    // Anything else a damaged blob could provoke (an allocation it asks for, a constructor's
    // own check): a refusal too, never an exception for the caller.
    if (error) *error = std::string("the blob could not be decoded: ") + e.what();
    return false;
  }
}

}  // namespace pkbarrier::api
