/* civetweb_openssl3.c — lets Debian 12's libcivetweb 1.15 use OpenSSL 3.
 *
 * Debian builds libcivetweb with OPENSSL_API_1_1 and without linking
 * OpenSSL: at mg_init_library(MG_FEATURES_SSL) it dlopen()s "libssl.so" and
 * looks up every function it uses by name. One of them,
 * SSL_get_peer_certificate, is not a symbol of OpenSSL 3's libssl.so.3
 * (there it is a macro for SSL_get1_peer_certificate), so the look-up fails
 * and civetweb runs without TLS (mg_init_library leaves MG_FEATURES_SSL
 * out of its answer, although mg_check_feature(2) says TLS is built in).
 *
 * This library has the soname "libssl.so" and needs libssl.so.3.
 * gpt-console loads it by its path before mg_init_library; civetweb's
 * dlopen("libssl.so") then gets this library (the dynamic loader matches
 * the soname of a library already loaded), and its dlsym() finds
 * SSL_get_peer_certificate here and every other function in libssl.so.3,
 * this library's dependency. Both functions return the peer's certificate
 * with its reference count raised (the caller frees it), so the one below
 * is an exact stand-in.
 */
#include <openssl/ssl.h>

/* OpenSSL 3 defines the old name as a macro for the new one. */
#undef SSL_get_peer_certificate

X509* SSL_get_peer_certificate(const SSL* s);

__attribute__((visibility("default"))) X509* SSL_get_peer_certificate(const SSL* s) {
  return SSL_get1_peer_certificate(s);
}
