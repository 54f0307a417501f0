// Live-figure rows (see figure_row.h).
#include "beltnav/widgets/figure_row.h"

#include <QFontDatabase>
#include <QFormLayout>
#include <QLabel>

namespace beltnav::widgets {

QLabel* addFigureRow(QFormLayout* form, QWidget* parent, const QString& object_name,
                     const QString& label) {
    auto* value = addFigureRow(form, new QLabel(parent), object_name, label);
    value->setTextInteractionFlags(Qt::TextSelectableByMouse);
    return value;
}

QLabel* addFigureRow(QFormLayout* form, QLabel* value, const QString& object_name,
                     const QString& label) {
    value->setObjectName(object_name);
    value->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
    value->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
    form->addRow(label, value);
    return value;
}

}  // namespace beltnav::widgets
