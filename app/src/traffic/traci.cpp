#include "traffic/traci.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace interplay::app {

namespace {

// TraCI's constants (SUMO's libsumo/TraCIConstants.h).
constexpr std::uint8_t kCmdSimStep = 0x02, kCmdClose = 0x7F, kCmdGetVehicle = 0xa4, kCmdSetVehicle = 0xc4;
constexpr std::uint8_t kVarIdList = 0x00, kVarSpeed = 0x40, kVarLanePosition = 0x56, kVarSpeedMode = 0xb3, kVarLaneChangeMode = 0xb6, kCmdChangeLane = 0x13;
constexpr std::uint8_t kTypeByte = 0x08, kTypeInt = 0x09, kTypeDouble = 0x0B, kTypeString = 0x0C, kTypeStringList = 0x0E,
                       kTypeCompound = 0x0F, kTypePosition2d = 0x01;
constexpr std::uint8_t kCmdSubscribeJunctionContext = 0x89, kResponseJunctionContext = 0x99, kDomainVehicle = 0xa4;
constexpr std::uint8_t kVarPosition = 0x42, kVarAngle = 0x43, kVarLength = 0x44, kVarDecel = 0x47, kVarTau = 0x48, kVarWidth = 0x4d,
                       kVarLaneId = 0x51, kVarAcceleration = 0x72, kVarMoveToXY = 0xb4, kVarHeight = 0xbc, kVarAddFull = 0x85;
constexpr double kInvalidDouble = -1073741824.0;  // TraCI's INVALID_DOUBLE_VALUE: "from now" / "to the end"

// Big-endian (network order) encoding.
std::string int32(std::int32_t v) {
  const std::uint32_t u = htonl(static_cast<std::uint32_t>(v));
  return std::string(reinterpret_cast<const char*>(&u), 4);
}
std::string float64(double v) {
  std::uint64_t u;
  std::memcpy(&u, &v, 8);
  std::string o(8, '\0');
  for (int i = 0; i < 8; ++i) o[static_cast<std::size_t>(i)] = static_cast<char>((u >> (56 - 8 * i)) & 0xff);
  return o;
}
std::string str(const std::string& s) { return int32(static_cast<std::int32_t>(s.size())) + s; }

// Reading a response.
struct Reader {
  const std::string& b;
  std::size_t at = 0;
  void need(std::size_t n) const {
    if (at + n > b.size()) throw std::runtime_error("TraCI: a response from SUMO ended early");
  }
  std::uint8_t u8() {
    need(1);
    return static_cast<std::uint8_t>(b[at++]);
  }
  std::int32_t i32() {
    need(4);
    std::uint32_t u;
    std::memcpy(&u, b.data() + at, 4);
    at += 4;
    return static_cast<std::int32_t>(ntohl(u));
  }
  double f64() {
    need(8);
    std::uint64_t u = 0;
    for (int i = 0; i < 8; ++i) u = (u << 8) | static_cast<std::uint8_t>(b[at++]);
    double v;
    std::memcpy(&v, &u, 8);
    return v;
  }
  std::string s() {
    const std::int32_t n = i32();
    if (n < 0) throw std::runtime_error("TraCI: a negative string length from SUMO");
    need(static_cast<std::size_t>(n));
    std::string o = b.substr(at, static_cast<std::size_t>(n));
    at += static_cast<std::size_t>(n);
    return o;
  }
  // A command's length field: one byte, or 0 and four bytes.
  std::size_t length() {
    const std::uint8_t l = u8();
    if (l) return l - 1u;
    return static_cast<std::size_t>(i32()) - 5u;
  }
};

}  // namespace

bool TraciClient::try_connect(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error(std::string("TraCI: socket: ") + std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0) {
    const int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);  // one small request per step
    fd_ = fd;
    return true;
  }
  ::close(fd);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return false;
}

TraciClient::~TraciClient() {
  if (fd_ >= 0) ::close(fd_);
}

int TraciClient::free_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error(std::string("TraCI: socket: ") + std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = 0;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 || getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    ::close(fd);
    throw std::runtime_error(std::string("TraCI: no free port: ") + std::strerror(errno));
  }
  ::close(fd);
  return ntohs(a.sin_port);
}

std::string TraciClient::exchange(std::uint8_t command, const std::string& content) {
  if (fd_ < 0) throw std::runtime_error("TraCI: not connected");
  std::string cmd;
  if (content.size() + 2 <= 255) cmd = std::string(1, static_cast<char>(content.size() + 2)) + static_cast<char>(command) + content;
  else cmd = std::string(1, '\0') + int32(static_cast<std::int32_t>(content.size() + 6)) + static_cast<char>(command) + content;
  const std::string msg = int32(static_cast<std::int32_t>(cmd.size() + 4)) + cmd;
  for (std::size_t sent = 0; sent < msg.size();) {
    const ssize_t n = send(fd_, msg.data() + sent, msg.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) throw std::runtime_error(errno == EAGAIN || errno == EWOULDBLOCK ? "TraCI: SUMO did not take a request in time (hung)"
                                                                               : "TraCI: SUMO closed the connection");
    sent += static_cast<std::size_t>(n);
  }
  const auto receive = [&](std::size_t n) {
    std::string b(n, '\0');
    for (std::size_t got = 0; got < n;) {
      const ssize_t r = recv(fd_, b.data() + got, n - got, 0);
      if (r < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
        throw std::runtime_error("TraCI: SUMO did not answer in time (hung)");
      if (r <= 0) throw std::runtime_error("TraCI: SUMO closed the connection");
      got += static_cast<std::size_t>(r);
    }
    return b;
  };
  const std::string head = receive(4);
  std::uint32_t total;
  std::memcpy(&total, head.data(), 4);
  total = ntohl(total);
  if (total < 4 || total > (64u << 20)) throw std::runtime_error("TraCI: a response of impossible length");
  const std::string body = receive(total - 4);
  Reader r{body};
  const std::size_t status_len = r.length();
  const std::size_t status_end = r.at + status_len;
  const std::uint8_t id = r.u8();
  const std::uint8_t result = r.u8();
  const std::string description = r.s();
  if (id != command) throw std::runtime_error("TraCI: SUMO answered another command");
  if (result != 0) throw std::runtime_error("TraCI: SUMO refused command 0x" + std::to_string(command) + ": " + description);
  r.at = status_end;
  return body.substr(r.at);
}

void TraciClient::step() {
  const std::string rest = exchange(kCmdSimStep, float64(0.0));  // 0: one step
  Reader r{rest};
  if (r.i32() != 0) throw std::runtime_error("TraCI: unexpected subscription results");
}

std::vector<sim::ExternalVehicle> TraciClient::step_subscribed() {
  const std::string rest = exchange(kCmdSimStep, float64(0.0));
  Reader r{rest};
  const std::int32_t n = r.i32();
  std::vector<sim::ExternalVehicle> out;
  for (std::int32_t k = 0; k < n; ++k) {
    const std::size_t len = r.length();
    const std::size_t end = r.at + len;
    const std::uint8_t id = r.u8();
    if (id != kResponseJunctionContext) {  // not ours (nothing else is subscribed): skip it
      r.at = end;
      continue;
    }
    r.s();                                 // the junction
    r.u8();                                // the domain
    const int vars = r.u8();
    const std::int32_t objects = r.i32();
    for (std::int32_t o = 0; o < objects; ++o) {
      sim::ExternalVehicle v;
      v.id = r.s();
      for (int q = 0; q < vars; ++q) {
        const std::uint8_t var = r.u8();
        const std::uint8_t status = r.u8();
        const std::uint8_t type = r.u8();
        if (status != 0) {  // an error: its value is a string
          const std::string why = r.s();
          throw std::runtime_error("TraCI: SUMO could not report vehicle " + v.id + ": " + why);
        }
        if (var == kVarPosition) {
          if (type != kTypePosition2d) throw std::runtime_error("TraCI: a position that is not 2D");
          v.front.x = r.f64();
          v.front.y = r.f64();
        } else if (var == kVarLaneId) {
          if (type != kTypeString) throw std::runtime_error("TraCI: a lane id that is not a string");
          v.lane = r.s();
        } else {
          if (type != kTypeDouble) throw std::runtime_error("TraCI: a vehicle value that is not a double");
          const double x = r.f64();
          if (var == kVarAngle) v.heading_rad = (90.0 - x) * (3.14159265358979323846 / 180.0);
          else if (var == kVarSpeed) v.speed_mps = x;
          else if (var == kVarAcceleration) v.accel_mps2 = x;
          else if (var == kVarLength) v.length_m = x;
          else if (var == kVarWidth) v.width_m = x;
        }
      }
      out.push_back(std::move(v));
    }
    if (r.at != end) throw std::runtime_error("TraCI: a subscription result of unexpected length");
  }
  return out;
}

void TraciClient::subscribe_all(const std::string& junction, double range_m) {
  const std::uint8_t vars[] = {kVarPosition, kVarAngle, kVarSpeed, kVarAcceleration, kVarLength, kVarWidth, kVarLaneId};
  std::string c = float64(kInvalidDouble) + float64(kInvalidDouble) + str(junction) + static_cast<char>(kDomainVehicle) + float64(range_m) +
                  static_cast<char>(sizeof vars);
  for (std::uint8_t v : vars) c += static_cast<char>(v);
  exchange(kCmdSubscribeJunctionContext, c);
}

void TraciClient::add_vehicle(const std::string& v, const std::string& route) {
  const auto s = [](const std::string& x) {
    std::string o;
    o.push_back(static_cast<char>(kTypeString));
    o += str(x);
    return o;
  };
  std::string c = std::string(1, static_cast<char>(kTypeCompound)) + int32(14) + s(route) + s("DEFAULT_VEHTYPE") + s("now") + s("first") +
                  s("base") + s("0") + s("current") + s("max") + s("current") + s("") + s("") + s("");
  c += std::string(1, static_cast<char>(kTypeInt)) + int32(0) + std::string(1, static_cast<char>(kTypeInt)) + int32(0);
  set_vehicle(kVarAddFull, v, c);
}

void TraciClient::set_double(std::uint8_t variable, const std::string& v, double value) {
  set_vehicle(variable, v, std::string(1, static_cast<char>(kTypeDouble)) + float64(value));
}
void TraciClient::set_tau(const std::string& v, double x) { set_double(kVarTau, v, x); }
void TraciClient::set_decel(const std::string& v, double x) { set_double(kVarDecel, v, x); }
void TraciClient::set_length(const std::string& v, double x) { set_double(kVarLength, v, x); }
void TraciClient::set_width(const std::string& v, double x) { set_double(kVarWidth, v, x); }
void TraciClient::set_height(const std::string& v, double x) { set_double(kVarHeight, v, x); }

void TraciClient::move_to_xy(const std::string& v, const std::string& edge, int lane, double x, double y, double angle, int keep_route) {
  set_vehicle(kVarMoveToXY, v,
              std::string(1, static_cast<char>(kTypeCompound)) + int32(6) + static_cast<char>(kTypeString) + str(edge) +
                  static_cast<char>(kTypeInt) + int32(lane) + static_cast<char>(kTypeDouble) + float64(x) + static_cast<char>(kTypeDouble) +
                  float64(y) + static_cast<char>(kTypeDouble) + float64(angle) + static_cast<char>(kTypeByte) +
                  static_cast<char>(keep_route));
}

void TraciClient::set_answer_timeout(double seconds) {
  timeval tv{};
  tv.tv_sec = static_cast<time_t>(seconds);
  tv.tv_usec = static_cast<suseconds_t>((seconds - static_cast<double>(tv.tv_sec)) * 1e6);
  setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  setsockopt(fd_, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
}

void TraciClient::set_vehicle(std::uint8_t variable, const std::string& vehicle, const std::string& typed_value) {
  exchange(kCmdSetVehicle, std::string(1, static_cast<char>(variable)) + str(vehicle) + typed_value);
}

std::string TraciClient::get_vehicle(std::uint8_t variable, const std::string& vehicle) {
  const std::string rest = exchange(kCmdGetVehicle, std::string(1, static_cast<char>(variable)) + str(vehicle));
  Reader r{rest};
  r.length();
  if (r.u8() != 0xb4 || r.u8() != variable || r.s() != vehicle) throw std::runtime_error("TraCI: an unexpected answer from SUMO");
  return rest.substr(r.at);  // type byte and value
}

void TraciClient::set_speed_mode(const std::string& v, int mode) { set_vehicle(kVarSpeedMode, v, std::string(1, kTypeInt) + int32(mode)); }
void TraciClient::set_lane_change_mode(const std::string& v, int mode) {
  set_vehicle(kVarLaneChangeMode, v, std::string(1, kTypeInt) + int32(mode));
}
void TraciClient::set_speed(const std::string& v, double speed) { set_vehicle(kVarSpeed, v, std::string(1, kTypeDouble) + float64(speed)); }
void TraciClient::change_lane(const std::string& v, int lane, double duration) {
  set_vehicle(kCmdChangeLane, v,
              std::string(1, kTypeCompound) + int32(2) + static_cast<char>(kTypeByte) + static_cast<char>(lane) +
                  static_cast<char>(kTypeDouble) + float64(duration));
}

double TraciClient::speed(const std::string& v) {
  const std::string t = get_vehicle(kVarSpeed, v);
  Reader r{t};
  if (r.u8() != kTypeDouble) throw std::runtime_error("TraCI: speed is not a double");
  return r.f64();
}

double TraciClient::lane_position(const std::string& v) {
  const std::string t = get_vehicle(kVarLanePosition, v);
  Reader r{t};
  if (r.u8() != kTypeDouble) throw std::runtime_error("TraCI: the lane position is not a double");
  return r.f64();
}

std::vector<std::string> TraciClient::vehicles() {
  const std::string t = get_vehicle(kVarIdList, "");
  Reader r{t};
  if (r.u8() != kTypeStringList) throw std::runtime_error("TraCI: the id list is not a string list");
  std::vector<std::string> o(static_cast<std::size_t>(std::max(r.i32(), 0)));
  for (std::string& s : o) s = r.s();
  return o;
}

bool TraciClient::has_vehicle_type(const std::string& type_id) {
  constexpr std::uint8_t kCmdGetVehicleType = 0xa5, kResponseGetVehicleType = 0xb5;
  const std::string rest = exchange(kCmdGetVehicleType, std::string(1, static_cast<char>(kVarIdList)) + str(""));
  Reader r{rest};
  r.length();
  if (r.u8() != kResponseGetVehicleType || r.u8() != kVarIdList) throw std::runtime_error("TraCI: an unexpected answer from SUMO");
  r.s();
  if (r.u8() != kTypeStringList) throw std::runtime_error("TraCI: the type list is not a string list");
  const std::int32_t n = r.i32();
  for (std::int32_t k = 0; k < n; ++k)
    if (r.s() == type_id) return true;
  return false;
}

void TraciClient::disconnect() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

std::string with_marker_vtype(const std::string& routes, const std::string& marker) {
  const auto at = routes.find("<routes>");
  if (at == std::string::npos) throw std::logic_error("with_marker_vtype: no <routes> element");
  std::string o = routes;
  o.insert(at + 8, "\n  <vType id=\"" + marker + "\"/>");
  return o;
}

void TraciClient::close() {
  if (fd_ < 0) return;
  try {
    exchange(kCmdClose, "");
  } catch (const std::runtime_error&) {
    // SUMO may close first; either way it ends.
  }
  ::close(fd_);
  fd_ = -1;
}

}  // namespace interplay::app
