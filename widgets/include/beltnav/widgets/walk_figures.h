// The live figures of a walk in a group box: steps, distance, cadence, last step length,
// heading, elapsed time, the session state (countdown) and the link health, in tabular digits.
#pragma once

#include <QGroupBox>
#include <QString>

class QLabel;
class QFormLayout;

namespace beltnav::device {
struct LiveProcessorDiagnostics;
struct LinkHealth;
enum class WalkState;
}  // namespace beltnav::device

namespace beltnav::widgets {

class WalkFigures : public QGroupBox {
    Q_OBJECT
  public:
    explicit WalkFigures(QWidget* parent = nullptr);

    void setFigures(const device::LiveProcessorDiagnostics& d);
    /// The session's state; a session that plays a replay reads "replaying", not "walking".
    void setState(device::WalkState state, double countdown_s, bool replaying = false);
    void setLinkHealth(const device::LinkHealth& health);
    /// During a replay the Link row tells of the recording, not of the live link behind it:
    /// the samples the recorded link lost (its sequence gaps) and any corrupt frames in the
    /// file, as the replay's own link decoded them.
    void setRecordedLink(const device::LinkHealth& replay_health);
    /// The text of one figure ("steps", "distance", "cadence", "step", "heading", "elapsed",
    /// "state", "link"), for tests.
    QString text(const QString& key) const;

  private:
    /// A figure row named "figure_<key>"; `made` is a label of another kind to use, or null.
    QLabel* add(QFormLayout* form, const QString& key, const QString& label,
                QLabel* made = nullptr);
};

}  // namespace beltnav::widgets
