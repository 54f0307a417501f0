// One "label: value" row of live figures, the look the link-health and walk panels share.
#pragma once

#include <QString>

class QFormLayout;
class QLabel;
class QWidget;

namespace beltnav::widgets {

/// Adds a row to `form` whose value is a live figure: monospace (tabular digits), right-aligned,
/// selectable, owned by `parent` and named `object_name` (for tests and lookups). Returns it.
QLabel* addFigureRow(QFormLayout* form, QWidget* parent, const QString& object_name,
                     const QString& label);
/// The same look for a label made by the caller (an ElidingLabel, say), not made selectable.
QLabel* addFigureRow(QFormLayout* form, QLabel* value, const QString& object_name,
                     const QString& label);

}  // namespace beltnav::widgets
