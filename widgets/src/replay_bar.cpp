// Replay bar.
#include "beltnav/widgets/replay_bar.h"

#include <QComboBox>
#include <QGridLayout>
#include <QProgressBar>
#include <QPushButton>
#include <algorithm>
#include <cmath>

namespace beltnav::widgets {

ReplayBar::ReplayBar(QWidget* parent) : QWidget(parent) {
    setObjectName(QStringLiteral("replayBar"));
    auto* grid = new QGridLayout(this);
    grid->setContentsMargins(0, 0, 0, 0);
    open_ = new QPushButton(tr("Open recording…"), this);
    open_->setObjectName(QStringLiteral("replayOpen"));
    stop_ = new QPushButton(tr("Stop"), this);
    stop_->setObjectName(QStringLiteral("replayStop"));
    stop_->setEnabled(false);
    speed_ = new QComboBox(this);
    speed_->setObjectName(QStringLiteral("replaySpeed"));
    speed_->addItem(tr("1×"), 1.0);
    speed_->addItem(tr("4×"), 4.0);
    speed_->addItem(tr("Max"), 0.0);
    speed_->setToolTip(tr("Replay speed: real time, four times, or as fast as possible"));
    progress_ = new QProgressBar(this);
    progress_->setObjectName(QStringLiteral("replayProgress"));
    progress_->setRange(0, 1000);
    progress_->setValue(0);
    progress_->setFormat(tr("no replay"));
    grid->addWidget(open_, 0, 0, 1, 2);
    grid->addWidget(speed_, 0, 2);
    grid->addWidget(stop_, 0, 3);
    grid->addWidget(progress_, 1, 0, 1, 4);
    connect(open_, &QPushButton::clicked, this, &ReplayBar::openRequested);
    connect(stop_, &QPushButton::clicked, this, &ReplayBar::stopRequested);
    connect(speed_, qOverload<int>(&QComboBox::currentIndexChanged), this,
            [this](int) { emit speedChanged(speed()); });
}

double ReplayBar::speed() const {
    return speed_->currentData().toDouble();
}

void ReplayBar::setSpeed(double speed) {
    for (int i = 0; i < speed_->count(); ++i)
        if (std::abs(speed_->itemData(i).toDouble() - speed) < 1e-9)
            speed_->setCurrentIndex(i);
}

void ReplayBar::setProgress(double position_s, double duration_s) {
    if (duration_s < 0.0) {  // a long recording, its length still being read
        progress_->setValue(0);
        progress_->setFormat(tr("%1 s / length being read…").arg(position_s, 0, 'f', 1));
        return;
    }
    const double f = duration_s > 0.0 ? std::clamp(position_s / duration_s, 0.0, 1.0) : 0.0;
    progress_->setValue(int(std::lround(f * 1000.0)));
    progress_->setFormat(tr("%1 / %2 s").arg(position_s, 0, 'f', 1).arg(duration_s, 0, 'f', 1));
}

void ReplayBar::setReplaying(bool replaying, const QString& name) {
    stop_->setEnabled(replaying);
    if (!name.isEmpty())
        progress_->setToolTip(name);
    if (!replaying && progress_->value() == 0)
        progress_->setFormat(tr("no replay"));
}

}  // namespace beltnav::widgets
