# Installation and CPack (DEB, TGZ).
