// VirtualTransport under a real event loop: it opens, streams about the set rate in wall-clock
// time, answers commands written to it, and reports a dropped and restored link.
#include <QElapsedTimer>
#include <QEventLoop>
#include <QSignalSpy>
#include <QTest>
#include <QTimer>

#include "beltnav/device/frame_decoder.h"
#include "beltnav/device/frame_encoder.h"
#include "beltnav/device/virtual_transport.h"
#include "test_support.h"

using namespace beltnav::device;

namespace {

QByteArray bytesOf(const Message& m) {
    const std::vector<std::uint8_t> f = FrameEncoder().frame(m);
    return QByteArray(reinterpret_cast<const char*>(f.data()), static_cast<qsizetype>(f.size()));
}

// Counts what the transport delivers.
struct Listener {
    std::size_t samples = 0;
    std::size_t acks = 0;
    std::size_t infos = 0;
    FrameDecoder decoder{[this](const Frame& f) {
        samples += f.frameType() == FrameType::Sample;
        acks += f.frameType() == FrameType::Ack;
        infos += f.frameType() == FrameType::DeviceInfo;
    }};
    void attach(Transport& t) {
        QObject::connect(&t, &Transport::bytesReceived, [this](const QByteArray& b) {
            decoder.feed(reinterpret_cast<const std::uint8_t*>(b.constData()),
                         static_cast<std::size_t>(b.size()));
        });
    }
};

void spin(int ms) {
    QEventLoop loop;
    QTimer::singleShot(ms, &loop, &QEventLoop::quit);
    loop.exec();
}

}  // namespace

class TestVirtualTransport : public QObject {
    Q_OBJECT

  private slots:
    void streamsInWallClockTime() {
        VirtualTransport t;
        QSignalSpy states(&t, &Transport::stateChanged);
        Listener host;
        host.attach(t);
        QCOMPARE(t.kind(), QStringLiteral("virtual"));
        QVERIFY(!t.write(bytesOf(Ping{1})));  // not open yet
        t.open();
        QCOMPARE(t.state(), Transport::State::Open);
        QCOMPARE(states.count(), 2);  // Opening, Open
        QVERIFY(t.module() != nullptr);
        QVERIFY(t.write(bytesOf(StartStreaming{})));
        QElapsedTimer wall;
        wall.start();
        spin(1000);
        const double elapsed_s = static_cast<double>(wall.elapsed()) / 1000.0;
        t.close();
        QCOMPARE(t.state(), Transport::State::Closed);
        qInfo("%zu samples in %.3f s of wall time", host.samples, elapsed_s);
        // 100 Hz against the wall clock on a busy machine: a loose range, no timing claims.
        QVERIFY2(host.samples >= 60 && host.samples <= 140,
                 qPrintable(QString::number(host.samples)));
        QCOMPARE(host.infos, std::size_t{1});  // the power-up announcement
        QCOMPARE(host.acks, std::size_t{1});
        QCOMPARE(host.decoder.diagnostics().sequence_gaps, 0u);
        QCOMPARE(host.decoder.diagnostics().crc_errors, 0u);

        // Closed, the module's clock stands still: no backlog on reopening.
        const double module_t = t.module()->time_s();
        spin(300);
        QCOMPARE(t.module()->time_s(), module_t);
        t.open();
        spin(200);
        t.close();
        QVERIFY(t.module()->time_s() - module_t < 1.0);
    }

    void dropsAndRestoresTheLink() {
        VirtualTransport t;
        Listener host;
        host.attach(t);
        QSignalSpy lost(&t, &Transport::linkLost);
        t.open();
        QVERIFY(t.write(bytesOf(StartStreaming{})));
        spin(200);
        const std::size_t before = host.samples;
        QVERIFY(before > 0);
        t.dropLink(QStringLiteral("cable pulled"));
        QCOMPARE(lost.count(), 1);
        QCOMPARE(lost.first().first().toString(), QStringLiteral("cable pulled"));
        QCOMPARE(t.state(), Transport::State::Reconnecting);
        QCOMPARE(t.lastError(), QStringLiteral("cable pulled"));
        QVERIFY(!t.write(bytesOf(Ping{2})));
        spin(200);
        QCOMPARE(host.samples, before);  // nothing arrives while the link is down
        t.restoreLink();
        QCOMPARE(t.state(), Transport::State::Open);
        QCOMPARE(t.reconnects(), 1);
        spin(200);
        QVERIFY(host.samples > before);
        // The module kept streaming meanwhile, so the host sees the hole as a sequence gap.
        QCOMPARE(host.decoder.diagnostics().sequence_gaps, 1u);
        QVERIFY(host.decoder.diagnostics().samples_lost >= 5);
        t.close();
    }
};

QTEST_GUILESS_MAIN(TestVirtualTransport)
#include "test_virtual_transport.moc"
