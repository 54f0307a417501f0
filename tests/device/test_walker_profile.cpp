// Walker profiles: JSON round trip and refusals, the profile file, and the known-distance
// fit recovering K (and K(f)) from synthetic steps whose true model is known in closed form.
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QTest>
#include <cmath>
#include <tuple>

#include "beltnav/device/walker_profile.h"
#include "test_support.h"

using namespace beltnav;
using namespace beltnav::device;

namespace {
/// A walk of `n` steps with amplitude a_max − a_min = `swing` at period `period_s`, whose
/// true length follows K(f) = k + slope·(f − f_ref) with p = 1/4.
core::KnownDistanceWalk syntheticWalk(int n, double swing, double period_s, double k, double slope,
                                      double f_ref) {
    core::KnownDistanceWalk w;
    double t = 0.0;
    for (int i = 0; i < n; ++i) {
        core::StepEvent e;
        e.index = i;
        t += period_s;
        e.t_s = t;
        // The first step of a walk has no period and is a walk end (walk_end_fraction of
        // its amplitude's length): a zero-range first step has no length either way.
        const double range = i == 0 ? 0.0 : swing;
        e.a_max_mps2 = 9.81 + 0.6 * range;
        e.a_min_mps2 = 9.81 - 0.4 * range;
        w.steps.push_back(e);
        w.distance_m += (k + slope * (1.0 / period_s - f_ref)) * std::pow(range, 0.25);
    }
    return w;
}
}  // namespace

class TestWalkerProfile : public QObject {
    Q_OBJECT
  private slots:
    void jsonRoundTrip() {
        WalkerProfile p;
        p.name = QStringLiteral("Ana");
        p.speed_adaptive = true;
        p.step_length.k = 0.51;
        p.step_length.k_per_hz = -0.07;
        p.step_length.reference_frequency_hz = 1.9;
        p.step_length.walk_end_fraction = 0.85;
        p.leg_length_m = 0.93;
        p.fit_note = QStringLiteral("by hand");
        WalkerProfile back;
        QString error;
        QVERIFY2(fromJson(toJson(p), back, &error), qPrintable(error));
        QCOMPARE(back.name, p.name);
        QCOMPARE(back.speed_adaptive, true);
        QCOMPARE(back.step_length.k, 0.51);
        QCOMPARE(back.step_length.k_per_hz, -0.07);
        QCOMPARE(back.step_length.reference_frequency_hz, 1.9);
        QCOMPARE(back.step_length.walk_end_fraction, 0.85);
        QCOMPARE(back.leg_length_m, 0.93);
        QCOMPARE(back.fit_note, p.fit_note);
        // A fixed-K profile never passes a slope to the pipeline.
        back.speed_adaptive = false;
        QCOMPARE(back.effectiveStepLength().k_per_hz, 0.0);

        QVERIFY(!fromJson(QJsonObject{{"k", -1.0}}, back, &error));
        QVERIFY(error.contains("K"));
        QVERIFY(!fromJson(QJsonObject{{"k", "big"}}, back, &error));
        QVERIFY(!fromJson(QJsonObject{{"model", "magic"}}, back, &error));
        QVERIFY(!fromJson(QJsonObject{{"leg_length_m", 0.0}}, back, &error));
        QVERIFY(!fromJson(QJsonObject{{"walk_end_fraction", 0.0}}, back, &error));
        QVERIFY(error.contains("walk-end"));
        // Finite but absurd: what a garbled file holds, refused before it reaches a walk.
        for (const auto& [key, value, says] :
             {std::tuple{"exponent", -1.0, "exponent"}, std::tuple{"exponent", 0.0, "exponent"},
              std::tuple{"exponent", 1e300, "exponent"}, std::tuple{"k", 1e308, "K"},
              std::tuple{"k_per_hz", 1e308, "k_per_hz"},
              std::tuple{"reference_frequency_hz", 0.0, "frequency"},
              std::tuple{"leg_length_m", 40.0, "leg length"}}) {
            QJsonObject o = toJson(p);
            o[QLatin1String(key)] = value;
            QVERIFY2(!fromJson(o, back, &error), key);
            QVERIFY2(error.contains(QLatin1String(says)), qPrintable(error));
        }
        QVERIFY2(fromJson(toJson(p), back, &error), qPrintable(error));  // p itself is fine
        // A tabulated K(f): read back point for point; refused when it is not one.
        p.step_length.k_table = {{1.15, 0.32}, {1.83, 0.44}, {2.17, 0.44}};
        QVERIFY2(fromJson(toJson(p), back, &error), qPrintable(error));
        QCOMPARE(back.step_length.k_table.size(), std::size_t(3));
        QCOMPARE(back.step_length.k_table[1].frequency_hz, 1.83);
        QCOMPARE(back.step_length.k_table[2].k, 0.44);
        QCOMPARE(back.effectiveStepLength().k_table.size(), std::size_t(3));
        back.speed_adaptive = false;
        QVERIFY(back.effectiveStepLength().k_table.empty());
        for (const auto& [table, says] :
             {std::pair{QJsonValue(QJsonArray{QJsonArray{1.0, 0.4}}), "two or more"},
              std::pair{QJsonValue(QJsonArray{QJsonArray{1.8, 0.4}, QJsonArray{1.2, 0.4}}), "rise"},
              std::pair{QJsonValue(QJsonArray{QJsonArray{1.2, 0.4}, QJsonArray{1.8, -0.4}}),
                        "positive"},
              std::pair{QJsonValue(QJsonArray{QJsonArray{0.0, 0.4}, QJsonArray{1.8, 0.4}}),
                        "(0, 10] Hz"},
              std::pair{QJsonValue(QJsonArray{QJsonArray{1.2, 0.4}, QJsonArray{1.8}}), "pairs"},
              std::pair{QJsonValue(QJsonArray{QJsonArray{1.2, "x"}, QJsonArray{1.8, 0.4}}),
                        "pairs"},
              std::pair{QJsonValue(3.0), "pairs"}}) {
            QJsonObject o = toJson(p);
            o[QStringLiteral("k_table")] = table;
            QVERIFY2(!fromJson(o, back, &error), says);
            QVERIFY2(error.contains(QLatin1String(says)), qPrintable(error));
        }
        p.step_length.k_table.clear();
        // A profile written before the factor existed reads with the default.
        QVERIFY(fromJson(QJsonObject{{"k", 0.5}}, back, &error));
        QCOMPARE(back.step_length.walk_end_fraction, core::StepLengthSettings{}.walk_end_fraction);
    }

    void profileFile() {
        QTemporaryDir dir;
        WalkerProfileList list;
        WalkerProfile a;
        a.name = QStringLiteral("A");
        WalkerProfile b;
        b.name = QStringLiteral("B");
        b.step_length.k = 0.6;
        list.upsert(a);
        list.upsert(b);
        b.step_length.k = 0.62;
        list.upsert(b);  // replaces, does not append
        list.current = QStringLiteral("B");
        const QString path = dir.filePath("walkers.json");
        QString error;
        QVERIFY2(saveWalkerProfiles(list, path, &error), qPrintable(error));
        const auto back = loadWalkerProfiles(path, &error);
        QVERIFY2(back, qPrintable(error));
        QCOMPARE(back->profiles.size(), std::size_t(2));
        QCOMPARE(back->current, QStringLiteral("B"));
        QVERIFY(back->find("B"));
        QCOMPARE(back->find("B")->step_length.k, 0.62);
        QVERIFY(!back->find("C"));
        QVERIFY(!loadWalkerProfiles(dir.filePath("none.json"), &error));
    }

    // A profile that cannot be read (here K 12.5, beyond kMaxStepLengthK) costs only itself:
    // the list loads with the others, names the bad one and why, and a save writes it back
    // as it was. It used to fail the whole list, and the workstation then saved the default
    // walker over every profile.
    void anUnreadableProfileIsKeptAside() {
        QTemporaryDir dir;
        const QString path = dir.filePath("walkers.json");
        const QJsonObject bob{{"name", "Bob"}, {"model", "fixed-k"}, {"k", 12.5}};
        {
            QFile f(path);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write(QJsonDocument(
                        QJsonObject{
                            {"format", "beltnav-walkers"},
                            {"version", 1},
                            {"profiles", QJsonArray{QJsonObject{{"name", "Anna"}, {"k", 0.52}}, bob,
                                                    // no profile at all: not a "Default walker"
                                                    42, QJsonValue::Null}},
                            {"current", "Anna"}})
                        .toJson());
        }
        QString error;
        auto list = loadWalkerProfiles(path, &error);
        QVERIFY(list);
        QCOMPARE(list->profiles.size(), std::size_t(1));
        QVERIFY(list->find("Anna"));
        QVERIFY(!list->find("Bob"));
        QVERIFY2(error.contains("Bob") && error.contains("at most 10"), qPrintable(error));
        QVERIFY2(error.contains("entry 3 skipped: not a profile") &&
                     error.contains("entry 4 skipped: not a profile"),
                 qPrintable(error));
        QCOMPARE(list->unreadable.size(), std::size_t(3));

        WalkerProfile carla;
        carla.name = QStringLiteral("Carla");
        list->upsert(carla);
        QVERIFY2(saveWalkerProfiles(*list, path, &error), qPrintable(error));
        QFile f(path);
        QVERIFY(f.open(QIODevice::ReadOnly));
        const QJsonArray saved =
            QJsonDocument::fromJson(f.readAll()).object().value("profiles").toArray();
        QCOMPARE(saved.size(), 5);
        QVERIFY(saved.contains(bob));  // byte for byte the entry it was
        QVERIFY(saved.contains(42) && saved.contains(QJsonValue::Null));
        const auto again = loadWalkerProfiles(path, &error);
        QVERIFY(again && again->find("Anna") && again->find("Carla"));
    }

    void fitRecoversFixedK() {
        const double k_true = 0.4321;
        const std::vector<core::KnownDistanceWalk> walks = {
            syntheticWalk(40, 4.0, 0.55, k_true, 0.0, 1.8),
            syntheticWalk(25, 2.5, 0.70, k_true, 0.0, 1.8)};
        const auto p = fitWalkerProfile(WalkerProfile{}, walks, false);
        QVERIFY(p);
        BELTNAV_COMPARE_NEAR(p->step_length.k, k_true, 1e-12);
        QCOMPARE(p->step_length.k_per_hz, 0.0);
        QVERIFY(!p->speed_adaptive);
        QVERIFY(p->fit_note.contains("0.00 m"));
        QVERIFY(!fitWalkerProfile(WalkerProfile{}, {core::KnownDistanceWalk{}}, false));
        // Two steps seen of a walk 100 times as long: the K that fits, 100 · k_true (43), is
        // not a profile's, and the fit says so instead of handing out a profile that no reader
        // would take back.
        core::KnownDistanceWalk few = walks[0];
        few.steps.resize(2);  // the first has no length; the second k_true · 4^(1/4)
        {
            core::KnownDistanceWalk w = few;
            w.distance_m = 100.0 * k_true * std::pow(4.0, 0.25);
            QString why;
            QVERIFY(!fitWalkerProfile(WalkerProfile{}, {w}, false, false, &why));
            QVERIFY2(why.contains("at most 10") && why.contains("distance"), qPrintable(why));
        }
        // A K within its bounds from a distance the steps cannot have covered: 20 times the
        // walk over two steps (6.1 m a step, K 8.6), or the 40-step walk said to be 1 mm or
        // 150 m long. Refused with the mean step; the walk's own distance (0.6 m a step) and
        // distances just inside a step's bounds are fitted.
        const core::KnownDistanceWalk& w40 = walks[0];
        const double n40 = static_cast<double>(w40.steps.size());
        const std::pair<core::KnownDistanceWalk, double> cases[] = {
            {few, 20.0 * k_true * std::pow(4.0, 0.25)},
            {w40, 0.001},
            {w40, 150.0},
            {w40, w40.distance_m},
            {w40, kMinMeanStepLength_m * n40 * 1.001},
            {w40, kMaxMeanStepLength_m * n40 * 0.999}};
        for (const auto& [walk, distance_m] : cases) {
            core::KnownDistanceWalk w = walk;
            w.distance_m = distance_m;
            const double mean_m = distance_m / static_cast<double>(w.steps.size());
            const bool plausible = mean_m >= kMinMeanStepLength_m && mean_m <= kMaxMeanStepLength_m;
            QString why;
            const auto fitted = fitWalkerProfile(WalkerProfile{}, {w}, false, false, &why);
            QVERIFY2(static_cast<bool>(fitted) == plausible, qPrintable(why));
            if (!plausible)
                QVERIFY2(why.contains(QStringLiteral("%1 m a step").arg(mean_m, 0, 'g', 3)) &&
                             why.contains("check the distance"),
                         qPrintable(why));
        }
        // Asked for the exponent, the same two paces (ranges 4 and 2.5 m/s²) tell it: the
        // walks were made with p = 1/4, and K comes back too.
        const auto e = fitWalkerProfile(WalkerProfile{}, walks, false, true);
        QVERIFY(e);
        BELTNAV_COMPARE_NEAR(e->step_length.exponent, 0.25, 1e-9);
        BELTNAV_COMPARE_NEAR(e->step_length.k, k_true, 1e-9);
        QVERIFY2(e->fit_note.contains("exponent p = 0.25"), qPrintable(e->fit_note));
        // One pace only: K alone, and the note says why.
        const auto same = fitWalkerProfile(WalkerProfile{}, {walks[0], walks[0]}, false, true);
        QVERIFY(same);
        QVERIFY2(same->fit_note.contains("too alike"), qPrintable(same->fit_note));
    }

    void fitRecoversSpeedAdaptiveK() {
        // Three speeds, the model's own form: the slope is identifiable.
        const double k = 0.5, slope = -0.06, f_ref = 1.8;
        std::vector<core::KnownDistanceWalk> walks = {
            syntheticWalk(30, 2.0, 1.0 / 1.3, k, slope, f_ref),
            syntheticWalk(30, 3.5, 1.0 / 1.8, k, slope, f_ref),
            syntheticWalk(30, 5.0, 1.0 / 2.3, k, slope, f_ref)};
        const auto p = fitWalkerProfile(WalkerProfile{}, walks, true);
        QVERIFY(p);
        QVERIFY(p->speed_adaptive);
        const core::StepLengthModel fitted(p->effectiveStepLength());
        // The fitted K(f) reproduces the true one at each speed, whatever its f_ref.
        for (double f : {1.3, 1.8, 2.3}) {
            const double truth = k + slope * (f - f_ref);
            BELTNAV_COMPARE_NEAR(fitted.gain(1.0 / f), truth, 1e-9);  // exact data
        }
        // Three paces make a table through them, and the note says so.
        QCOMPARE(p->step_length.k_table.size(), std::size_t(3));
        QVERIFY2(p->fit_note.contains("through 3 paces"), qPrintable(p->fit_note));
        // Refitted as a fixed K from that profile, no table is left behind.
        const auto fixed = fitWalkerProfile(*p, walks, false);
        QVERIFY(fixed);
        QVERIFY(fixed->step_length.k_table.empty());
        const auto exponent = fitWalkerProfile(*p, walks, false, true);
        QVERIFY(exponent);
        QVERIFY(exponent->step_length.k_table.empty());
        // One speed only: the fit falls back to a fixed K.
        const auto one = fitWalkerProfile(WalkerProfile{}, {walks[1], walks[1]}, true);
        QVERIFY(one);
        QVERIFY(!one->speed_adaptive);
    }
};

QTEST_APPLESS_MAIN(TestWalkerProfile)
#include "test_walker_profile.moc"
