# tetdrill-gui: Qt 6 Widgets front end with native-window VTK views (../shared/PLATFORM.md, trap 2).
