// A one-line label that never pushes its neighbours aside or clips a word in half: what does not
// fit ends in "…", and the whole text is its tooltip while it is cut.
#pragma once

#include <QLabel>

namespace beltnav::widgets {

/// A QLabel for one line of plain text of any length (status messages, link summaries).
/// text() is always the whole text; only the drawing is shortened, from the right, to the width
/// the layout gives. The minimum width is that of "…", so a layout can shrink it freely.
class ElidingLabel : public QLabel {
    Q_OBJECT
  public:
    explicit ElidingLabel(QWidget* parent = nullptr);

    /// The text as drawn at the label's current width: text() or its start followed by "…".
    QString shownText() const;
    /// Whether shownText() is shorter than text().
    bool isElided() const;

    QSize minimumSizeHint() const override;

  protected:
    void paintEvent(QPaintEvent* event) override;
    /// A tooltip event shows the whole text while it is cut, and the label's own tooltip (if
    /// any) otherwise.
    bool event(QEvent* event) override;
};

}  // namespace beltnav::widgets
