// session.cpp: the conflict alerts of `ascent watch` from an SBS-1 log fed line by line, with
// libascent from C++ (docs/C.md). Prints one JSON line per alert per update, the fields of
// `watch --out-jsonl`'s alerts: time_s, ids, callsigns, tier, probability, first_loss_s,
// earliest_loss_s, modes, modes_probability, place {lat, lon, alt_m}. scripts/ci-c.sh compares
// them with `watch --sbs-file LOG --speed max --backend cpu --out-jsonl`.
//
//   c++ -std=c++17 -Wall -Wextra -Werror session.cpp $(pkg-config --cflags --libs ascent) -o session
//   ./session replay.sbs [MODEL [THREADS]]
//
// MODEL is an embedded model's name (default h11-k5); THREADS the CPU backend's worker threads
// (default 0: every core).
//
// A live app does the same with the lines (or its own decoded reports, ascent_session_push_report)
// as they arrive, and calls ascent_session_finish only when it stops.
#include <ascent.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

namespace {

struct FreeModel {
    void operator()(AscentModel *m) const { ascent_model_free(m); }
};
struct FreeSession {
    void operator()(AscentSession *s) const { ascent_session_free(s); }
};
using Model = std::unique_ptr<AscentModel, FreeModel>;
using Session = std::unique_ptr<AscentSession, FreeSession>;

// Throws the call's error, with this thread's last error message.
void check(AscentStatus s, const char *what) {
    if (s != ASCENT_STATUS_OK) {
        throw std::runtime_error(std::string(what) + ": " + ascent_last_error() + " (" +
                                 ascent_status_name(s) + ")");
    }
}

const char *tier_name(AscentTier t) {
    switch (t) {
    case ASCENT_TIER_NONE: return "none";
    case ASCENT_TIER_ADVISORY: return "advisory";
    case ASCENT_TIER_CAUTION: return "caution";
    case ASCENT_TIER_WARNING: return "warning";
    }
    return "?";
}

// A callsign as JSON: a string, or null when none was heard.
std::string callsign(const AscentAircraft &a) {
    return a.callsign[0] ? "\"" + std::string(a.callsign) + "\"" : "null";
}

struct Counts {
    unsigned long updates = 0, alerts = 0;
};

// Runs every update that is due and prints its alerts.
void drain(AscentSession *s, Counts &n) {
    for (;;) {
        bool ran = false;
        check(ascent_session_step(s, &ran), "ascent_session_step");
        if (!ran) {
            return;
        }
        AscentUpdate u;
        check(ascent_session_update(s, &u), "ascent_session_update");
        n.updates++;
        for (size_t j = 0; j < u.alerts; j++) {
            AscentAlert al;
            AscentAircraft a, b;
            check(ascent_session_alert(s, j, &al), "ascent_session_alert");
            check(ascent_session_aircraft(s, al.a, &a), "ascent_session_aircraft");
            check(ascent_session_aircraft(s, al.b, &b), "ascent_session_aircraft");
            std::printf(
                "{\"time_s\": %.17g, \"ids\": [\"%s\", \"%s\"], \"callsigns\": [%s, %s], "
                "\"tier\": \"%s\", \"probability\": %.17g, \"first_loss_s\": %.17g, "
                "\"earliest_loss_s\": %.17g, \"modes\": [%u, %u], \"modes_probability\": %.17g, "
                "\"place\": {\"lat\": %.17g, \"lon\": %.17g, \"alt_m\": %.17g}}\n",
                u.time_s, a.id, b.id, callsign(a).c_str(), callsign(b).c_str(),
                tier_name(al.tier), al.probability, al.first_loss_s, al.earliest_loss_s,
                al.modes[0], al.modes[1], al.modes_probability, al.place_lat_deg,
                al.place_lon_deg, al.place_alt_ft * 0.3048);
            n.alerts++;
        }
    }
}

int run(const char *path, const char *name, unsigned threads) {
    std::ifstream log(path);
    if (!log) {
        std::cerr << "session: cannot read " << path << "\n";
        return 1;
    }
    AscentModel *m = nullptr;
    check(ascent_model_embedded(name, &m), "ascent_model_embedded");
    Model model(m);
    AscentSessionOptions o;
    check(ascent_session_options_default(&o), "ascent_session_options_default");
    o.backend = ASCENT_BACKEND_CPU;
    o.threads = threads;
    AscentSession *s = nullptr;
    check(ascent_session_new(model.get(), nullptr, &o, &s), "ascent_session_new");
    Session session(s);
    model.reset();  // the session keeps what it needs

    Counts n;
    unsigned long malformed = 0;
    std::string line;
    while (std::getline(log, line)) {
        AscentStatus st = ascent_session_push_sbs(session.get(), line.data(), line.size());
        if (st == ASCENT_STATUS_PARSE) {
            malformed++;  // counted, as watch counts it; the session goes on
        } else {
            check(st, "ascent_session_push_sbs");
        }
        drain(session.get(), n);
    }
    check(ascent_session_finish(session.get()), "ascent_session_finish");
    drain(session.get(), n);
    std::cerr << "session: " << n.updates << " updates, " << n.alerts << " alerts, " << malformed
              << " malformed lines\n";
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    if (argc < 2 || argc > 4) {
        std::cerr << "usage: session LOG.sbs [MODEL [THREADS]]\n";
        return 2;
    }
    try {
        unsigned threads = argc == 4 ? static_cast<unsigned>(std::stoul(argv[3])) : 0;
        return run(argv[1], argc >= 3 ? argv[2] : "h11-k5", threads);
    } catch (const std::exception &e) {
        std::cerr << "session: " << e.what() << "\n";
        return 1;
    }
}
