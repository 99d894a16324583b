// The paper's 7x7 fuzzy-PI step on fuzzylite (the C++ library), for scripts/bench-compare.
// Same controller as cellctl's: inputs e, de on [-1, 1] clamped, seven triangles centred at
// -1, -2/3, ..., 1 with half-width 1/3, Table I, min for AND, max aggregation; output either
// singletons at the centres with the weighted average (eq. 5) or the same triangles with the
// centroid (fuzzylite integrates it numerically). The step around it: e_k, de_k, scaling
// ki = kp = 0.1, kx = 0.5, |du| <= 0.5, |u| <= 20, on the benchmark's error signal.
//
// Prints one JSON line per defuzzifier: ns per step (median of 5 repeats) and the largest
// difference from the u sequence cellctl computed (read from the files given as argv[1],
// singleton, and argv[2], centroid).
#include <fl/Headers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

using namespace fl;

static const char* LABELS[7] = {"NL", "NM", "NS", "ZR", "PS", "PM", "PL"};
// Table I as printed: rows de = PL down to NL, columns e = NL .. PL.
static const char* TABLE[7][7] = {
    {"NL", "NM", "NS", "ZR", "PM", "PL", "PL"}, {"NL", "NL", "NM", "ZR", "PM", "PL", "PL"},
    {"NL", "NL", "NS", "ZR", "PS", "PL", "PL"}, {"NL", "NM", "NS", "ZR", "PS", "PM", "PL"},
    {"NL", "NL", "NS", "ZR", "PS", "PL", "PL"}, {"NL", "NL", "NM", "ZR", "PM", "PL", "PL"},
    {"NL", "NL", "NM", "ZR", "PS", "PM", "PL"}};

static InputVariable* input(const char* name) {
    InputVariable* v = new InputVariable;
    v->setName(name);
    v->setRange(-1.0, 1.0);
    v->setLockValueInRange(true);
    for (int i = 0; i < 7; ++i) {
        double c = -1.0 + i / 3.0;
        v->addTerm(new Triangle(LABELS[i], c - 1.0 / 3.0, c, c + 1.0 / 3.0));
    }
    return v;
}

static Engine* engine(bool singleton) {
    Engine* eng = new Engine;
    eng->addInputVariable(input("e"));
    eng->addInputVariable(input("de"));
    OutputVariable* du = new OutputVariable;
    du->setName("du");
    du->setRange(-1.0, 1.0);
    du->setDefaultValue(0.0);
    du->setAggregation(new Maximum);
    for (int i = 0; i < 7; ++i) {
        double c = -1.0 + i / 3.0;
        if (singleton)
            du->addTerm(new Constant(LABELS[i], c));
        else
            du->addTerm(new Triangle(LABELS[i], c - 1.0 / 3.0, c, c + 1.0 / 3.0));
    }
    if (singleton)
        du->setDefuzzifier(new WeightedAverage);
    else
        du->setDefuzzifier(new Centroid(200));
    eng->addOutputVariable(du);
    RuleBlock* rb = new RuleBlock;
    rb->setConjunction(new Minimum);
    rb->setDisjunction(new Maximum);
    rb->setImplication(singleton ? nullptr : new Minimum);
    rb->setActivation(new General);
    for (int r = 0; r < 7; ++r)
        for (int c = 0; c < 7; ++c) {
            std::string rule = std::string("if e is ") + LABELS[c] + " and de is " + LABELS[6 - r] +
                               " then du is " + TABLE[r][c];
            rb->addRule(Rule::parse(rule, eng));
        }
    eng->addRuleBlock(rb);
    std::string status;
    if (!eng->isReady(&status)) {
        std::fprintf(stderr, "fuzzylite engine not ready: %s\n", status.c_str());
        std::exit(2);
    }
    return eng;
}

static std::vector<double> signal() {
    std::vector<double> s(1024);
    for (int k = 0; k < 1024; ++k) s[k] = 12.0 * std::sin(k * 0.377) + 3.0 * std::cos(k * 2.1);
    return s;
}

struct Step {
    Engine* eng;
    InputVariable* e;
    InputVariable* de;
    OutputVariable* du;
    double e_prev = 0.0, u = 0.0;
    bool primed = false;
    double step(double err) {
        double d = primed ? err - e_prev : 0.0;
        e->setValue(0.1 * err);
        de->setValue(0.1 * d);
        eng->process();
        double y = du->getValue();
        if (std::isnan(y)) y = 0.0;
        double inc = std::min(0.5, std::max(-0.5, 0.5 * y));
        u = std::min(20.0, std::max(-20.0, u + inc));
        e_prev = err;
        primed = true;
        return u;
    }
};

int main(int argc, char** argv) {
    std::vector<double> sig = signal();
    for (int singleton = 1; singleton >= 0; --singleton) {
        std::vector<double> want;
        int arg = singleton ? 1 : 2;
        if (argc > arg) {
            std::ifstream f(argv[arg]);
            double x;
            while (f >> x) want.push_back(x);
        }
        Engine* eng = engine(singleton);
        Step s{eng, eng->getInputVariable("e"), eng->getInputVariable("de"),
               eng->getOutputVariable("du")};
        double worst = 0.0;
        for (size_t k = 0; k < want.size(); ++k)
            worst = std::max(worst, std::fabs(s.step(sig[k % 1024]) - want[k]));
        const long n = singleton ? 200000 : 20000;
        std::vector<double> per;
        volatile double sink = 0.0;
        for (int r = 0; r < 5; ++r) {
            auto t0 = std::chrono::steady_clock::now();
            for (long k = 0; k < n; ++k) sink = sink + s.step(sig[k & 1023]);
            auto t1 = std::chrono::steady_clock::now();
            per.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / n);
        }
        std::sort(per.begin(), per.end());
        std::printf("{\"name\":\"fuzzylite_%s\",\"ns_per_step\":%.2f,\"max_abs_diff_u\":%s}\n",
                    singleton ? "weighted_average" : "centroid200", per[2],
                    !want.empty() ? std::to_string(worst).c_str() : "null");
        delete eng;
    }
    return 0;
}
