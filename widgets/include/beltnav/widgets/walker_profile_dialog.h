// Edits a walker profile: name, fixed K or the speed-adaptive K(f), the exponent, leg length.
#pragma once

#include <QDialog>

#include "beltnav/device/walker_profile.h"

class QLineEdit;
class QComboBox;
class QDoubleSpinBox;
class QLabel;

namespace beltnav::widgets {

class WalkerProfileDialog : public QDialog {
    Q_OBJECT
  public:
    explicit WalkerProfileDialog(const device::WalkerProfile& profile, QWidget* parent = nullptr);
    device::WalkerProfile profile() const;

  private:
    void updateEnabled();

    device::WalkerProfile base_;
    QLineEdit* name_ = nullptr;
    QComboBox* model_ = nullptr;
    QDoubleSpinBox* k_ = nullptr;
    QDoubleSpinBox* exponent_ = nullptr;
    QDoubleSpinBox* slope_ = nullptr;
    QDoubleSpinBox* f_ref_ = nullptr;
    QDoubleSpinBox* leg_ = nullptr;
    QLabel* note_ = nullptr;
    QLabel* table_ = nullptr;  ///< the tabulated K(f), when the profile has one
};

}  // namespace beltnav::widgets
