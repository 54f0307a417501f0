// "Walk a known distance": the steps of the last walk and the distance really walked fit the
// walker's K (or K(f), or K with the exponent p, over several such walks) through
// device::fitWalkerProfile.
#pragma once

#include <QDialog>
#include <optional>
#include <vector>

#include "beltnav/core/step_length.h"
#include "beltnav/device/walker_profile.h"

class QLineEdit;
class QCheckBox;
class QLabel;
class QPushButton;

namespace beltnav::widgets {

class KnownDistanceDialog : public QDialog {
    Q_OBJECT
  public:
    /// `steps`: the last walk's detected steps; `earlier`: walks kept from before (for K(f)).
    KnownDistanceDialog(const device::WalkerProfile& profile,
                        const std::vector<core::StepEvent>& steps,
                        const std::vector<core::KnownDistanceWalk>& earlier,
                        QWidget* parent = nullptr);

    void setDistance_m(double distance_m);
    /// A walk that turned more than this (°) is not the straight walk the fit assumes; the
    /// dialog says so and asks for the distance along the path walked. 30° is well above a
    /// straight walk's few degrees of sway and drift, and below any corner taken.
    static constexpr double kMaxStraightTurn_deg = 30.0;
    /// How far the walk turned (core::headingSpread_rad); the warning shows above
    /// kMaxStraightTurn_deg. Not set: no warning.
    void setTurned_rad(double turned_rad);
    /// The fitted profile for the distance typed; nullopt and `why` without steps or when
    /// the fit is out of a profile's bounds (device::fitWalkerProfile). OK is enabled only
    /// with a fit.
    std::optional<device::WalkerProfile> fitted(QString* why = nullptr) const;
    /// The walks used: the earlier ones plus this one.
    std::vector<core::KnownDistanceWalk> walks() const;

  private:
    void update();

    device::WalkerProfile profile_;
    std::vector<core::StepEvent> steps_;
    std::vector<core::KnownDistanceWalk> earlier_;
    /// The distance typed (m); NaN while the box is empty or holds no number.
    double distance_m() const;
    QLineEdit* distance_ = nullptr;
    QCheckBox* adaptive_ = nullptr;
    QCheckBox* exponent_ = nullptr;
    QLabel* result_ = nullptr;
    QLabel* not_straight_ = nullptr;
    QPushButton* ok_ = nullptr;
};

}  // namespace beltnav::widgets
