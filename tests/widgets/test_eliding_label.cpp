// ElidingLabel, the one-line label of the status bar and the walk figures' link row: however
// long its text, its parent's minimum width stays (a plain QLabel's grows, the contrast that
// shows the check can fail); what does not fit is cut at the right with "…", and the whole
// text is its tooltip while it is cut, its own tooltip when it is not.
#include <QApplication>
#include <QHBoxLayout>
#include <QHelpEvent>
#include <QLabel>
#include <QTest>
#include <QToolTip>

#include "beltnav/widgets/eliding_label.h"

using namespace beltnav;

namespace {
const QString kLong = QStringLiteral(
    "Rate step 4 refused: the module turned 3.2 °/s about another axis than the table's, "
    "level the table or seat the module square in its holder, then capture the step again.");

/// The minimum width of a row holding `label` beside a fixed one, with `label` showing `text`.
int rowMinimumWidth(QLabel* label, const QString& text) {
    QWidget row;
    auto* layout = new QHBoxLayout(&row);
    label->setParent(&row);
    layout->addWidget(label, 1);
    layout->addWidget(new QLabel(QStringLiteral("Virtual belt module · 100 Hz · lost 0"), &row));
    label->setText(QStringLiteral("short"));
    layout->activate();
    const int before = row.minimumSizeHint().width();
    label->setText(text);
    layout->invalidate();
    layout->activate();
    const int after = row.minimumSizeHint().width();
    label->setParent(nullptr);
    return after - before;
}
}  // namespace

class TestElidingLabel : public QObject {
    Q_OBJECT
  private slots:
    void aLongTextDoesNotWidenItsParent() {
        auto* plain = new QLabel;
        QVERIFY(rowMinimumWidth(plain, kLong) > 300);
        delete plain;
        auto* eliding = new widgets::ElidingLabel;
        QCOMPARE(rowMinimumWidth(eliding, kLong), 0);
        delete eliding;
    }

    void whatDoesNotFitEndsInAnEllipsis() {
        widgets::ElidingLabel label;
        label.setToolTip(QStringLiteral("What the activity line is"));
        label.setText(kLong);
        label.resize(240, label.sizeHint().height());
        label.show();
        QVERIFY(QTest::qWaitForWindowExposed(&label));
        QCOMPARE(label.text(), kLong);
        QVERIFY(label.isElided());
        const QString shown = label.shownText();
        QVERIFY2(shown.endsWith(QStringLiteral("…")), qPrintable(shown));
        QVERIFY2(kLong.startsWith(shown.chopped(1)), qPrintable(shown));
        QVERIFY(shown.size() > 10);
        QVERIFY(label.fontMetrics().horizontalAdvance(shown) <= label.contentsRect().width());
        QHelpEvent tip(QEvent::ToolTip, QPoint(5, 5), label.mapToGlobal(QPoint(5, 5)));
        QApplication::sendEvent(&label, &tip);
        QCOMPARE(QToolTip::text(), kLong);
        QToolTip::hideText();

        // Wide enough: the whole text, and the label's own tooltip.
        label.resize(label.fontMetrics().horizontalAdvance(kLong) + 20, label.height());
        QVERIFY(!label.isElided());
        QCOMPARE(label.shownText(), kLong);
        QHelpEvent tip2(QEvent::ToolTip, QPoint(5, 5), label.mapToGlobal(QPoint(5, 5)));
        QApplication::sendEvent(&label, &tip2);
        QCOMPARE(QToolTip::text(), QStringLiteral("What the activity line is"));
        QToolTip::hideText();
    }
};

QTEST_MAIN(TestElidingLabel)
#include "test_eliding_label.moc"
