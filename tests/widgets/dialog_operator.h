// A test helper that answers modal dialogs as an operator would, for the widget tests that
// drive a file dialog (Export Calibration, from the menu or the wizard's Save page).
#pragma once

#include <QAbstractButton>
#include <QApplication>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QLineEdit>
#include <QMessageBox>
#include <QObject>
#include <QStringList>
#include <QTest>
#include <QTimer>
#include <utility>

namespace beltnav::test {

// Answers the modal dialogs that Export Calibration opens, as an operator would: the file
// dialog gets `path`, a question gets `answer` (its text is kept in `asked`).
class DialogOperator : public QObject {
  public:
    DialogOperator(QString path, QMessageBox::StandardButton answer)
        : path_(std::move(path)), answer_(answer) {
        connect(&poll_, &QTimer::timeout, this, &DialogOperator::act);
        poll_.start(20);
    }
    QStringList asked;
    int file_dialogs = 0;

  private:
    void act() {
        QWidget* modal = QApplication::activeModalWidget();
        if (auto* files = qobject_cast<QFileDialog*>(modal)) {
            ++file_dialogs;
            // Typed into the name box as a person would (selectFile() races the dialog's
            // own choice of name when the folder changes).
            auto* name = files->findChild<QLineEdit*>(QStringLiteral("fileNameEdit"));
            QVERIFY(name);
            name->setText(path_);
            auto* buttons = files->findChild<QDialogButtonBox*>();
            QVERIFY(buttons);
            for (QAbstractButton* b : buttons->buttons())
                if (buttons->buttonRole(b) == QDialogButtonBox::AcceptRole)
                    b->click();  // Save
        } else if (auto* box = qobject_cast<QMessageBox*>(modal)) {
            asked << box->text();
            box->button(answer_)->click();
        }
    }
    QString path_;
    QMessageBox::StandardButton answer_;
    QTimer poll_;
};

}  // namespace beltnav::test
