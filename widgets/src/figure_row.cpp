// Live-figure rows (see figure_row.h).
#include "beltnav/widgets/figure_row.h"

#include <QFontDatabase>
#include <QFormLayout>
#include <QLabel>

namespace beltnav::widgets {

QLabel* addFigureRow(QFormLayout* form, QWidget* parent, const QString& object_name,
                     const QString& label) {
    auto* value = new QLabel(parent);
    value->setObjectName(object_name);
    value->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
    value->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
    value->setTextInteractionFlags(Qt::TextSelectableByMouse);
    form->addRow(label, value);
    return value;
}

}  // namespace beltnav::widgets
