// sumo/shim.cpp - the SUMO shim behind sumo_shim.h. This one source is
// compiled twice: with AEV_SHIM_TRACI=0 against libsumo (SUMO in this
// process) and with AEV_SHIM_TRACI=1 against libtraci (a TCP client). The two
// libraries share their API under different namespaces, so only `api`
// differs. Every entry point runs inside guard(), which turns every
// exception into -1 and a message: nothing C++ leaves this file.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <netinet/in.h>
#include <stdexcept>
#include <string>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#if AEV_SHIM_TRACI
#include <libsumo/libtraci.h>
namespace api = libtraci;
#define AEV_SHIM_NAME "traci"
#define AEV_SHIM_TABLE aev_sumo_api_traci
#else
#include <libsumo/libsumo.h>
namespace api = libsumo;
#define AEV_SHIM_NAME "libsumo"
#define AEV_SHIM_TABLE aev_sumo_api_libsumo
#endif

#include "status_impl.h"
#include "sumo/sumo_shim.h"

// SUMO's TCP layer throws tcpip::SocketException, whose header
// (foreign/tcpip/socket.h) Debian does not install. This mirrors its
// declaration so that the guard can name it.
namespace tcpip {
class SocketException : public std::runtime_error {
public:
  explicit SocketException(std::string what) : std::runtime_error(what) {}
};
} // namespace tcpip

struct aev_sumo {
  std::string error;
  std::vector<std::string> departed, arrived, teleported, collided;
  std::vector<std::string> vanished; // gone without arriving (removed)
  // The vehicles subscribed and not arrived yet, with their subscribe()
  // flags: to read them by getters in a step whose subscription results
  // were cut short (step_recover).
  std::map<std::string, int> subscribed;
  std::vector<std::string> ids;          // of the states below
  std::vector<std::string> lanes, roads; // of the states below
  std::vector<aev_sumo_vehicle_state> states;
  std::string info_type, info_vclass, info_param; // of the last vehicle_info
  std::string pos_lane, pos_road;                 // of the last position
  std::string option;                             // of the last option()
  int min_expected = 0;
  double dt = 1.0;
  bool open = false;
  bool shared = false; // connected to (--connect): other clients may be there
  pid_t child = -1;    // traci: the SUMO this shim started
};

namespace {

// Runs f; returns 0, or -1 with the exception's text in msg.
template <typename F> int guard(char *msg, size_t size, F &&f) {
  const char *what = nullptr;
  std::string text;
  try {
    f();
    return 0;
  } catch (const libsumo::TraCIException &e) {
    text = std::string("SUMO: ") + e.what();
  } catch (const libsumo::FatalTraCIError &e) {
    text = std::string("the connection to the SUMO process broke (SUMO "
                       "exited, was killed, or stopped on an error: its own "
                       "message, if any, is printed above): ") +
           e.what();
  } catch (const tcpip::SocketException &e) {
    text = std::string("the connection to the SUMO process broke (SUMO "
                       "exited, was killed, or stopped on an error: its own "
                       "message, if any, is printed above): ") +
           e.what();
  } catch (const std::exception &e) {
    text = e.what();
  } catch (...) {
    what = "unknown C++ exception in the SUMO shim";
  }
  if (msg && size) {
    const char *src = what ? what : text.c_str();
    size_t n = std::strlen(src);
    // SUMO's messages often end in a newline.
    while (n && (src[n - 1] == '\n' || src[n - 1] == '\r'))
      n--;
    // One too long (a path of thousands of bytes) is cut in its middle,
    // as aev_error_set cuts, so that the reason at its end stays.
    aev__format_cut(msg, size, "%.*s", static_cast<int>(n), src);
    // and some have one inside: one line, for logs and run.json.
    for (char *c = msg; *c; c++)
      if (*c == '\n' || *c == '\r') *c = ' ';
  }
  return -1;
}

// The same for calls on a session: the message is kept in the session.
template <typename F> int sguard(aev_sumo *s, F &&f) {
  char msg[AEV_SUMO_MSG_SIZE];
  int rc = guard(msg, sizeof msg, f);
  if (rc != 0) {
    try {
      s->error = msg;
    } catch (...) { // no memory for the message: keep the previous one
    }
  }
  return rc;
}

// Only what the coupling needs: in libsumo these five variables together
// cost about as much per vehicle and step as SUMO's own step does
// (docs/performance.md, section 3), so the positions are subscribed only
// when every step is sampled. The acceleration is the change of speed over
// the step, and the road is the lane's edge, so neither is asked for.
const std::vector<int> kVehicleVars = {
    libsumo::VAR_SPEED, libsumo::VAR_SLOPE, libsumo::VAR_POSITION,
    libsumo::VAR_LANEPOSITION, libsumo::VAR_LANE_ID};
// What each step needs when positions are only sampled now and then.
const std::vector<int> kMotionVars = {libsumo::VAR_SPEED, libsumo::VAR_SLOPE};
// The same on a flat net, where the slope is 0 everywhere.
const std::vector<int> kFlatVehicleVars = {
    libsumo::VAR_SPEED, libsumo::VAR_POSITION, libsumo::VAR_LANEPOSITION,
    libsumo::VAR_LANE_ID};
const std::vector<int> kFlatMotionVars = {libsumo::VAR_SPEED};

const std::vector<int> kSimVars = {libsumo::VAR_DEPARTED_VEHICLES_IDS,
                                   libsumo::VAR_ARRIVED_VEHICLES_IDS,
                                   libsumo::VAR_TELEPORT_STARTING_VEHICLES_IDS,
                                   libsumo::VAR_TELEPORT_ENDING_VEHICLES_IDS,
                                   libsumo::VAR_COLLIDING_VEHICLES_IDS,
                                   libsumo::VAR_MIN_EXPECTED_VEHICLES};

// The casts go through the raw pointer: a dynamic_pointer_cast would copy
// the shared_ptr (two atomic operations) for every value of every vehicle.
double as_double(const libsumo::TraCIResults &r, int var,
                 double missing = 0.0) {
  auto it = r.find(var);
  if (it == r.end()) return missing;
  const libsumo::TraCIResult *v = it->second.get();
  if (auto d = dynamic_cast<const libsumo::TraCIDouble *>(v)) return d->value;
  auto i = dynamic_cast<const libsumo::TraCIInt *>(v);
  return i ? static_cast<double>(i->value) : 0.0;
}

// Assigns into out (keeping its buffer) rather than building a new string.
void as_string(const libsumo::TraCIResults &r, int var, std::string &out) {
  auto it = r.find(var);
  auto s = it == r.end()
               ? nullptr
               : dynamic_cast<const libsumo::TraCIString *>(it->second.get());
  if (s)
    out = s->value;
  else
    out.clear();
}

std::vector<std::string> as_list(const libsumo::TraCIResults &r, int var) {
  auto it = r.find(var);
  if (it == r.end()) return {};
  auto l = std::dynamic_pointer_cast<libsumo::TraCIStringList>(it->second);
  return l ? l->value : std::vector<std::string>();
}

void subscribe_simulation() {
  api::Simulation::subscribe(kSimVars);
}

// Did a signal cut short the wait for SUMO that failed with this message?
// libtraci's reads return on EINTR (aevsim's handlers do not restart them)
// and it reports the errno as text, strerror's in this process's locale.
// In aevsim only the stop signals and their grace alarm are caught: the
// run is being stopped.
bool interrupted(const char *message) {
  return std::strstr(message, std::strerror(EINTR)) != nullptr;
}

// libtraci reports its connection retries on stdout, where aevsim writes its
// results (and JSON): while connecting, stdout goes to stderr.
class StdoutToStderr {
public:
  StdoutToStderr() {
    std::cout.flush();
    std::fflush(stdout);
    saved_ = dup(STDOUT_FILENO);
    if (saved_ >= 0) dup2(STDERR_FILENO, STDOUT_FILENO);
  }
  ~StdoutToStderr() {
    std::cout.flush();
    std::fflush(stdout);
    if (saved_ >= 0) {
      dup2(saved_, STDOUT_FILENO);
      close(saved_);
    }
  }
  StdoutToStderr(const StdoutToStderr &) = delete;
  StdoutToStderr &operator=(const StdoutToStderr &) = delete;

private:
  int saved_;
};

#if AEV_SHIM_TRACI
// A TCP port free now (the kernel's choice), for SUMO's --remote-port.
int free_port() {
  int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("cannot open a socket");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  int port = -1;
  if (bind(fd, reinterpret_cast<sockaddr *>(&a), sizeof a) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr *>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  close(fd);
  if (port < 0) throw std::runtime_error("cannot find a free TCP port");
  return port;
}

// How a child ended, for a message.
std::string exit_text(int status) {
  if (WIFEXITED(status))
    return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return "was killed by signal " + std::to_string(WTERMSIG(status));
  return "stopped";
}

// Starts SUMO (argv[0] found on PATH) as a child listening on a free port
// and connects to it. libtraci's own start retries the connection for 60 s
// whatever happened to SUMO; here a SUMO that exits at start-up (a bad
// option, sumo-gui without a display) is reported as soon as it has.
void start_child(const std::vector<std::string> &cmd, aev_sumo *s) {
  const int port = free_port();
  std::vector<std::string> words = cmd;
  words.push_back("--remote-port");
  words.push_back(std::to_string(port));
  std::vector<char *> args;
  for (std::string &w : words)
    args.push_back(&w[0]);
  args.push_back(nullptr);
  std::cout.flush();
  std::fflush(nullptr);
  pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("cannot start " + cmd[0]);
  if (pid == 0) {
    execvp(args[0], args.data());
    std::fprintf(stderr, "cannot run %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  s->child = pid;
  // SUMO loads its net before it listens: a large one takes seconds.
  for (int attempt = 0;; attempt++) {
    int status;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      s->child = -1;
      throw std::runtime_error(cmd[0] + " " + exit_text(status) +
                               " before it accepted the connection (its own "
                               "message, if any, is printed above)");
    }
    try {
      api::Simulation::init(port, 0, "localhost");
      return;
    } catch (const tcpip::SocketException &e) {
      // A stop signal while SUMO has not answered yet (it loads its net,
      // or waits for another client: --num-clients): no more attempts.
      if (interrupted(e.what())) throw;
      if (attempt >= 1200) { // 120 s
        kill(pid, SIGKILL);
        throw;
      }
    }
    if (usleep(100000) != 0 && errno == EINTR)
      throw std::runtime_error(std::string("waiting for SUMO to accept the "
                                           "connection: ") +
                               std::strerror(EINTR));
  }
}

// Ends the SUMO this shim started at once, and reaps it: one that does not
// answer (stopped, or waiting for a client that never comes) would not
// exit by itself, and SIGKILL ends a stopped process too.
void kill_child(aev_sumo *s) {
  if (s->child <= 0) return;
  kill(s->child, SIGKILL);
  while (waitpid(s->child, nullptr, 0) < 0 && errno == EINTR) {
  }
  s->child = -1;
}

// Waits for the SUMO this shim started, which exits once the connection is
// closed; one that does not within 10 s is killed.
void reap_child(aev_sumo *s) {
  if (s->child <= 0) return;
  for (int i = 0; i < 100; i++) {
    if (waitpid(s->child, nullptr, WNOHANG) != 0) {
      s->child = -1;
      return;
    }
    usleep(100000);
  }
  kill_child(s);
}
#endif

// Closes the connection; false when SUMO did not answer: a signal cut the
// wait for its answer short after a second or more (the grace alarm cuts
// a wait 3 s or more after the one before). A close cut short sooner (a
// stop signal just as the run closed) says nothing of SUMO, and one that
// failed otherwise had an answer: perhaps to the call that was cut short,
// not to the close, but SUMO has the close command then and ends by itself.
bool close_simulation() {
  char msg[AEV_SUMO_MSG_SIZE];
  const auto t0 = std::chrono::steady_clock::now();
  if (guard(msg, sizeof msg, [] { api::Simulation::close(); }) == 0)
    return true;
  return !interrupted(msg) ||
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(1);
}

int shim_start(const char *const *argv, int argc, aev_sumo **out, char *msg,
               size_t size) {
  *out = nullptr;
  std::unique_ptr<aev_sumo> s(new (std::nothrow) aev_sumo());
  if (!s) {
    std::snprintf(msg, size, "out of memory");
    return -1;
  }
  int rc = guard(msg, size, [&] {
    std::vector<std::string> cmd(argv, argv + argc);
    StdoutToStderr redirect;
#if AEV_SHIM_TRACI
    start_child(cmd, s.get());
#else
    api::Simulation::start(cmd);
#endif
    s->open = true;
    subscribe_simulation();
    s->dt = api::Simulation::getDeltaT();
  });
  if (rc != 0) {
#if AEV_SHIM_TRACI
    // A stop signal before SUMO had answered (it loads its net, is stopped,
    // or waits for a second client): the SUMO started has simulated
    // nothing and is killed at once; it would wait for its client for ever
    // (and one waiting for a client does not end on SIGTERM).
    bool cut_short = msg && size && interrupted(msg);
    if (cut_short)
      std::snprintf(msg, size,
                    "a signal came before SUMO had answered: the SUMO "
                    "started was killed");
    if (s->open && !close_simulation()) cut_short = true;
    if (cut_short) kill_child(s.get());
    if (s->child > 0) kill(s->child, SIGTERM);
    reap_child(s.get());
#else
    if (s->open) close_simulation();
#endif
    return -1;
  }
  *out = s.release();
  return 0;
}

int shim_connect(const char *host, int port, int order, aev_sumo **out,
                 char *msg, size_t size) {
  *out = nullptr;
#if AEV_SHIM_TRACI
  std::unique_ptr<aev_sumo> s(new (std::nothrow) aev_sumo());
  if (!s) {
    std::snprintf(msg, size, "out of memory");
    return -1;
  }
  int rc = guard(msg, size, [&] {
    // Few retries: a port nobody listens on should fail in seconds.
    StdoutToStderr redirect;
    try {
      api::Simulation::init(port, 2, host);
    } catch (const std::exception &e) {
      if (interrupted(e.what()))
        throw std::runtime_error("a signal came before SUMO had answered");
      // Nothing was connected, so nothing "broke": say what to check.
      // After its last retry libtraci closes the socket it never opened and
      // reports that ("send failed: Broken pipe"), which says nothing; its
      // retries, printed above, give the reason (e.g. "Connection refused").
      const std::string why = e.what();
      throw std::runtime_error(
          "no SUMO accepted the connection (is one running there with "
          "--remote-port " +
          std::to_string(port) + "?)" +
          (why.find("Broken pipe") != std::string::npos
               ? std::string("; libtraci's attempts are printed above")
               : ": " + why));
    }
    s->open = true;
    s->shared = true;
    if (order > 0) api::Simulation::setOrder(order);
    subscribe_simulation();
    s->dt = api::Simulation::getDeltaT();
  });
  if (rc != 0) {
    if (s->open) close_simulation();
    return -1;
  }
  *out = s.release();
  return 0;
#else
  (void)host, (void)port, (void)order;
  std::snprintf(msg, size,
                "libsumo cannot connect to a running SUMO; use "
                "the traci backend");
  return -1;
#endif
}

void shim_close(aev_sumo *s) {
  if (!s) return;
  bool answered = !s->open || close_simulation();
#if AEV_SHIM_TRACI
  // A SUMO that did not answer the close is not going to exit.
  if (!answered) kill_child(s);
  reap_child(s);
#else
  (void)answered;
#endif
  delete s;
}

const char *shim_last_error(const aev_sumo *s) {
  return s->error.c_str();
}

double shim_delta_t(aev_sumo *s) {
  return s->dt;
}

int shim_end_time(aev_sumo *s, double *end_s) {
  return sguard(s, [&] { *end_s = api::Simulation::getEndTime(); });
}

int shim_time(aev_sumo *s, double *time_s) {
  return sguard(s, [&] { *time_s = api::Simulation::getTime(); });
}

// libtraci 1.15 throws this while it parses a step's subscription results
// when one of them carries an error status: the answer for a vehicle that
// another TraCI client removed. The results parsed before it are kept, the
// rest of that step's answer is lost (it was received whole: the connection
// stays in step), and SUMO drops that subscription. The simulation's own
// subscription, the first made, comes first and is whole. (Its arrived list
// is the one to use: Simulation::getArrivedIDList lists the removed vehicle
// as arrived in that step, the subscription does not list it at all.)
const char kSubscriptionError[] = "Subscription response error";

// Did the simulation subscription's results come whole?
bool whole(const libsumo::TraCIResults &sim) {
  for (int var : kSimVars)
    if (!sim.count(var)) return false;
  return true;
}

// After a step whose subscription results were cut short: every subscribed
// vehicle without a result is read by getters (the variables it subscribed),
// or, when SUMO no longer knows it, is listed as vanished. (Off the net is
// not gone: a vehicle in a teleport is off getIDList and still known.)
void step_recover(aev_sumo *s, libsumo::SubscriptionResults &all) {
  for (auto it = s->subscribed.begin(); it != s->subscribed.end();) {
    const std::string &id = it->first;
    auto got = all.find(id);
    if (got != all.end() && got->second.count(libsumo::VAR_SPEED)) {
      ++it;
      continue;
    }
    double speed = 0.0;
    bool known = true;
    try {
      speed = api::Vehicle::getSpeed(id);
    } catch (const libsumo::TraCIException &e) {
      // "Vehicle 'ID' is not known": gone. Any other answer is not
      // understood here and fails the step, as it did before.
      if (std::strstr(e.what(), "is not known") == nullptr) throw;
      known = false;
    }
    if (!known) {
      if (got != all.end()) all.erase(got);
      s->vanished.push_back(id);
      it = s->subscribed.erase(it);
      continue;
    }
    const int flags = it->second;
    libsumo::TraCIResults &r = all[id];
    r[libsumo::VAR_SPEED] = std::make_shared<libsumo::TraCIDouble>(speed);
    if (!(flags & AEV_SUMO_SUB_NO_SLOPE))
      r[libsumo::VAR_SLOPE] =
          std::make_shared<libsumo::TraCIDouble>(api::Vehicle::getSlope(id));
    if (flags & AEV_SUMO_SUB_POSITION) {
      r[libsumo::VAR_POSITION] = std::make_shared<libsumo::TraCIPosition>(
          api::Vehicle::getPosition(id));
      r[libsumo::VAR_LANEPOSITION] = std::make_shared<libsumo::TraCIDouble>(
          api::Vehicle::getLanePosition(id));
      r[libsumo::VAR_LANE_ID] =
          std::make_shared<libsumo::TraCIString>(api::Vehicle::getLaneID(id));
    }
    if (flags & AEV_SUMO_SUB_WAITING)
      r[libsumo::VAR_WAITING_TIME] = std::make_shared<libsumo::TraCIDouble>(
          api::Vehicle::getWaitingTime(id));
    ++it;
  }
}

// A vehicle that another TraCI client removed is in no arrived list of the
// simulation subscription (SUMO 1.15); Simulation::getArrivedIDList lists
// it, in the step after the removal. One that was subscribed is found by
// step_recover; any other only here, and is listed as vanished too, so that
// the count of vehicles running drops. Only a SUMO connected to has other
// clients: the getter, one round trip more per step, is asked only then.
void find_removed_by_others(aev_sumo *s) {
  for (const std::string &id : api::Simulation::getArrivedIDList())
    if (std::find(s->arrived.begin(), s->arrived.end(), id) ==
            s->arrived.end() &&
        std::find(s->vanished.begin(), s->vanished.end(), id) ==
            s->vanished.end())
      s->vanished.push_back(id);
}

int shim_step(aev_sumo *s, double *time_s) {
  return sguard(s, [&] {
    bool cut_short = false;
    try {
      api::Simulation::step();
    } catch (const libsumo::TraCIException &e) {
      if (std::strncmp(e.what(), kSubscriptionError,
                       sizeof kSubscriptionError - 1) != 0 ||
          !whole(api::Simulation::getSubscriptionResults()))
        throw;
      cut_short = true;
    }
    // After the step that handled time t, SUMO's clock already reads
    // t + dt; the states (and SUMO's own outputs) are those of time t.
    *time_s = api::Simulation::getTime() - s->dt;
    const libsumo::TraCIResults sim = api::Simulation::getSubscriptionResults();
    s->departed = as_list(sim, libsumo::VAR_DEPARTED_VEHICLES_IDS);
    s->arrived = as_list(sim, libsumo::VAR_ARRIVED_VEHICLES_IDS);
    s->teleported = as_list(sim, libsumo::VAR_TELEPORT_ENDING_VEHICLES_IDS);
    // A teleport that would end beyond the arrival edge ends the trip in
    // the step it starts: the vehicle is in the starting and the arrived
    // lists, never in the ending one.
    for (const std::string &id :
         as_list(sim, libsumo::VAR_TELEPORT_STARTING_VEHICLES_IDS))
      if (std::find(s->arrived.begin(), s->arrived.end(), id) !=
          s->arrived.end())
        s->teleported.push_back(id);
    s->collided = as_list(sim, libsumo::VAR_COLLIDING_VEHICLES_IDS);
    s->min_expected =
        static_cast<int>(as_double(sim, libsumo::VAR_MIN_EXPECTED_VEHICLES));
    for (const std::string &id : s->arrived)
      s->subscribed.erase(id);
    s->vanished.clear();
    libsumo::SubscriptionResults all =
        api::Vehicle::getAllSubscriptionResults();
    if (cut_short) step_recover(s, all);
    if (s->shared) find_removed_by_others(s);
    size_t n = all.size();
    s->ids.resize(n);
    s->lanes.resize(n);
    s->roads.resize(n);
    s->states.resize(n);
    size_t i = 0;
    for (const auto &kv : all) {
      const libsumo::TraCIResults &r = kv.second;
      aev_sumo_vehicle_state &st = s->states[i];
      s->ids[i] = kv.first;
      as_string(r, libsumo::VAR_LANE_ID, s->lanes[i]);
      // A lane id is its edge id, '_', and the lane index.
      size_t cut = s->lanes[i].rfind('_');
      s->roads[i].assign(s->lanes[i], 0,
                         cut == std::string::npos ? s->lanes[i].size() : cut);
      st.speed_mps = as_double(r, libsumo::VAR_SPEED);
      st.slope_deg = as_double(r, libsumo::VAR_SLOPE);
      st.lane_pos_m = as_double(r, libsumo::VAR_LANEPOSITION);
      // not subscribed (AEV_SUMO_SUB_WAITING): NAN
      st.waiting_s = as_double(r, libsumo::VAR_WAITING_TIME, std::nan(""));
      st.x_m = st.y_m = 0.0;
      auto p = r.find(libsumo::VAR_POSITION);
      if (p != r.end()) {
        auto pos =
            dynamic_cast<const libsumo::TraCIPosition *>(p->second.get());
        if (pos) st.x_m = pos->x, st.y_m = pos->y;
      }
      i++;
    }
    // Pointers into the strings only after every string is in place.
    for (size_t k = 0; k < n; k++) {
      s->states[k].id = s->ids[k].c_str();
      s->states[k].lane_id = s->lanes[k].c_str();
      s->states[k].road_id = s->roads[k].c_str();
    }
  });
}

int shim_min_expected(const aev_sumo *s) {
  return s->min_expected;
}
size_t shim_departed_count(const aev_sumo *s) {
  return s->departed.size();
}
const char *shim_departed(const aev_sumo *s, size_t i) {
  return s->departed[i].c_str();
}
size_t shim_arrived_count(const aev_sumo *s) {
  return s->arrived.size();
}
const char *shim_arrived(const aev_sumo *s, size_t i) {
  return s->arrived[i].c_str();
}
size_t shim_collided_count(const aev_sumo *s) {
  return s->collided.size();
}
const char *shim_collided(const aev_sumo *s, size_t i) {
  return s->collided[i].c_str();
}
size_t shim_teleported_count(const aev_sumo *s) {
  return s->teleported.size();
}
const char *shim_teleported(const aev_sumo *s, size_t i) {
  return s->teleported[i].c_str();
}
size_t shim_state_count(const aev_sumo *s) {
  return s->states.size();
}
const aev_sumo_vehicle_state *shim_state(const aev_sumo *s, size_t i) {
  return &s->states[i];
}
size_t shim_vanished_count(const aev_sumo *s) {
  return s->vanished.size();
}
const char *shim_vanished(const aev_sumo *s, size_t i) {
  return s->vanished[i].c_str();
}

int shim_vtype_exists(aev_sumo *s, const char *type_id, int *exists) {
  return sguard(s, [&] {
    *exists = 0;
    for (const std::string &t : api::VehicleType::getIDList())
      if (t == type_id) *exists = 1;
  });
}

int shim_vehicle_info(aev_sumo *s, const char *id, aev_sumo_vehicle_info *o) {
  return sguard(s, [&] {
    s->info_type = api::Vehicle::getTypeID(id);
    s->info_vclass = api::Vehicle::getVehicleClass(id);
    s->info_param = api::VehicleType::getParameter(s->info_type, "aev.vehicle");
    o->accel_mps2 = api::Vehicle::getAccel(id);
    o->decel_mps2 = api::Vehicle::getDecel(id);
    o->max_speed_mps = api::Vehicle::getMaxSpeed(id);
    o->speed_mps = api::Vehicle::getSpeed(id);
    o->slope_deg = api::Vehicle::getSlope(id);
    o->type_id = s->info_type.c_str();
    o->vclass = s->info_vclass.c_str();
    o->aev_vehicle = s->info_param.c_str();
    o->has_battery = 0;
    o->battery_max_wh = 0.0;
    o->battery_actual_wh = std::nan("");
    // Only vehicles with the battery device answer this key, and asking one
    // without it makes libtraci print an error: ask only when the vehicle or
    // its type says it has one, or the caller knows devices may be present.
    std::string has = api::Vehicle::getParameter(id, "has.battery.device");
    if (has.empty())
      has = api::VehicleType::getParameter(s->info_type, "has.battery.device");
    if (has != "true" && has != "1" && !o->probe_battery) return;
    char unused[8];
    guard(unused, sizeof unused, [&] {
      std::string cap = api::Vehicle::getParameter(
          id, "device.battery.maximumBatteryCapacity");
      if (!cap.empty()) {
        o->battery_max_wh = std::stod(cap);
        o->has_battery = 1;
      }
      std::string now = api::Vehicle::getParameter(
          id, "device.battery.actualBatteryCapacity");
      if (!now.empty()) o->battery_actual_wh = std::stod(now);
    });
  });
}

int shim_subscribe(aev_sumo *s, const char *id, int flags) {
  return sguard(s, [&] {
    bool pos = flags & AEV_SUMO_SUB_POSITION;
    bool flat = flags & AEV_SUMO_SUB_NO_SLOPE;
    const std::vector<int> &vars =
        pos ? (flat ? kFlatVehicleVars : kVehicleVars)
            : (flat ? kFlatMotionVars : kMotionVars);
    if (!(flags & AEV_SUMO_SUB_WAITING)) {
      api::Vehicle::subscribe(id, vars);
    } else {
      std::vector<int> more = vars;
      more.push_back(libsumo::VAR_WAITING_TIME);
      api::Vehicle::subscribe(id, more);
    }
    s->subscribed[id] = flags;
  });
}

int shim_option(aev_sumo *s, const char *name, const char **value) {
  return sguard(s, [&] {
    s->option = api::Simulation::getOption(name);
    *value = s->option.c_str();
  });
}

int shim_position(aev_sumo *s, const char *id, aev_sumo_vehicle_state *st) {
  return sguard(s, [&] {
    libsumo::TraCIPosition p = api::Vehicle::getPosition(id);
    st->x_m = p.x;
    st->y_m = p.y;
    st->lane_pos_m = api::Vehicle::getLanePosition(id);
    s->pos_lane = api::Vehicle::getLaneID(id);
    size_t cut = s->pos_lane.rfind('_');
    s->pos_road = s->pos_lane.substr(
        0, cut == std::string::npos ? s->pos_lane.size() : cut);
    st->lane_id = s->pos_lane.c_str();
    st->road_id = s->pos_road.c_str();
  });
}

int shim_set_accel(aev_sumo *s, const char *id, double a) {
  return sguard(s, [&] { api::Vehicle::setAccel(id, a); });
}
int shim_set_decel(aev_sumo *s, const char *id, double d) {
  return sguard(s, [&] { api::Vehicle::setDecel(id, d); });
}
int shim_set_max_speed(aev_sumo *s, const char *id, double v) {
  return sguard(s, [&] { api::Vehicle::setMaxSpeed(id, v); });
}
int shim_set_speed(aev_sumo *s, const char *id, double v) {
  return sguard(s, [&] { api::Vehicle::setSpeed(id, v); });
}
int shim_set_stop(aev_sumo *s, const char *id, const char *edge, double pos,
                  int lane, double duration) {
  return sguard(s,
                [&] { api::Vehicle::setStop(id, edge, pos, lane, duration); });
}
int shim_set_param(aev_sumo *s, const char *id, const char *key,
                   const char *value) {
  return sguard(s, [&] { api::Vehicle::setParameter(id, key, value); });
}
int shim_set_color(aev_sumo *s, const char *id, int r, int g, int b, int a) {
  return sguard(
      s, [&] { api::Vehicle::setColor(id, libsumo::TraCIColor(r, g, b, a)); });
}

} // namespace

// Designated order, one per line, so that a new entry cannot slip into the
// wrong slot.
// clang-format off
extern "C" const aev_sumo_api AEV_SHIM_TABLE = {
    AEV_SUMO_SHIM_ABI,
    AEV_SHIM_NAME,
    shim_start,
    shim_connect,
    shim_close,
    shim_last_error,
    shim_delta_t,
    shim_end_time,
    shim_time,
    shim_step,
    shim_min_expected,
    shim_departed_count,
    shim_departed,
    shim_arrived_count,
    shim_arrived,
    shim_teleported_count,
    shim_teleported,
    shim_collided_count,
    shim_collided,
    shim_state_count,
    shim_state,
    shim_vanished_count,
    shim_vanished,
    shim_vtype_exists,
    shim_vehicle_info,
    shim_subscribe,
    shim_option,
    shim_position,
    shim_set_accel,
    shim_set_decel,
    shim_set_max_speed,
    shim_set_speed,
    shim_set_stop,
    shim_set_param,
    shim_set_color,
};
// clang-format on
