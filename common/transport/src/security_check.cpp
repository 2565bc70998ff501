// Checks a participant's DDS Security material before a vendor sees it, so that a bad file is
// a clear error naming it (the vendors only say that the participant could not be created).
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>

#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include "coplan/transport.hpp"

namespace coplan {
namespace {

template <class T, void (*F)(T*)>
struct Free {
  void operator()(T* p) const { F(p); }
};
using X509Ptr = std::unique_ptr<X509, Free<X509, X509_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Free<EVP_PKEY, EVP_PKEY_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Free<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Free<X509_STORE_CTX, X509_STORE_CTX_free>>;
using BioPtr = std::unique_ptr<BIO, Free<BIO, BIO_free_all>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Free<PKCS7, PKCS7_free>>;

std::string OpensslError() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "unknown reason";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

X509Ptr ReadCert(const std::string& path, std::string* why) {
  BioPtr b(BIO_new_file(path.c_str(), "r"));
  if (!b) {
    *why = path + ": cannot be read";
    return nullptr;
  }
  X509Ptr c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) *why = path + ": not a PEM certificate (" + OpensslError() + ")";
  return c;
}

// The certificate is valid now and signed by the CA.
std::string Verify(X509* cert, X509* ca, const std::string& cert_path, const std::string& ca_path) {
  StorePtr store(X509_STORE_new());
  StoreCtxPtr ctx(X509_STORE_CTX_new());
  if (!store || !ctx || X509_STORE_add_cert(store.get(), ca) != 1 ||
      X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr) != 1)
    return cert_path + ": cannot be checked (" + OpensslError() + ")";
  if (X509_verify_cert(ctx.get()) == 1) return "";
  const int err = X509_STORE_CTX_get_error(ctx.get());
  if (err == X509_V_ERR_CERT_HAS_EXPIRED) return cert_path + ": expired";
  if (err == X509_V_ERR_CERT_NOT_YET_VALID) return cert_path + ": not yet valid";
  return cert_path + ": not issued by " + ca_path + " (" + X509_verify_cert_error_string(err) + ")";
}

// An S/MIME document signed by the permissions CA, unaltered.
// *text (when given) gets the signed content.
std::string VerifySigned(const std::string& path, X509* ca, const std::string& ca_path, std::string* text = nullptr) {
  BioPtr in(BIO_new_file(path.c_str(), "r"));
  if (!in) return path + ": cannot be read";
  BIO* content = nullptr;
  Pkcs7Ptr p7(SMIME_read_PKCS7(in.get(), &content));
  BioPtr content_owner(content);
  if (!p7) return path + ": not an S/MIME signed document (" + OpensslError() + ")";
  StorePtr store(X509_STORE_new());
  if (!store || X509_STORE_add_cert(store.get(), ca) != 1) return path + ": cannot be checked (" + OpensslError() + ")";
  BioPtr out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1)
    return path + ": its signature does not verify with " + ca_path +
           " (altered, or signed by another CA: " + OpensslError() + ")";
  if (text) {
    char* data = nullptr;
    const long n = BIO_get_mem_data(out.get(), &data);
    text->assign(data != nullptr && n > 0 ? data : "", n > 0 ? static_cast<size_t>(n) : 0);
  }
  return "";
}

// A grant's <validity>: now must lie between every <not_before> and <not_after> (ISO 8601, UTC,
// as the DDS Security permissions write them); else the file and the date are named (a vendor
// only says it cannot create the participant).
std::string ValidityProblem(const std::string& path, const std::string& text) {
  const std::time_t now = std::time(nullptr);
  const auto parse = [](const std::string& v, std::time_t* t) {
    std::tm tm{};
    if (std::sscanf(v.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour, &tm.tm_min,
                    &tm.tm_sec) != 6)
      return false;
    tm.tm_year -= 1900;
    tm.tm_mon -= 1;
    *t = timegm(&tm);
    return true;
  };
  for (const char* tag : {"not_before", "not_after"}) {
    const std::string open = std::string("<") + tag + ">", close = std::string("</") + tag + ">";
    for (size_t at = text.find(open); at != std::string::npos; at = text.find(open, at + 1)) {
      const size_t from = at + open.size(), to = text.find(close, from);
      if (to == std::string::npos) break;
      const std::string value = text.substr(from, to - from);
      std::time_t t = 0;
      if (!parse(value, &t)) return path + ": " + tag + " '" + value.substr(0, 40) + "' is not a date";
      if (tag[4] == 'b' && now < t) return path + ": not valid before " + value + " (UTC)";
      if (tag[4] == 'a' && now > t) return path + ": expired on " + value + " (UTC)";
    }
  }
  return "";
}

}  // namespace

namespace {

// A CA's private key inside the folder a mission reads: whoever reads the mission's material
// could sign identities and grants of their own. make-pki.sh keeps them in DIR.ca.
std::string CaKeyInside(const std::string& dir) {
  std::error_code ec;
  for (const std::string& d : {dir, dir + "/private"}) {
    for (const auto& e : std::filesystem::directory_iterator(d, ec)) {
      const std::string name = e.path().filename().string();
      if (name.find("ca_key") != std::string::npos || name.find("ca.key") != std::string::npos)
        return e.path().string() +
               ": a CA's private key is in the folder a mission reads (anyone reading it could sign identities): "
               "keep the CA keys apart (make-pki.sh writes them to " +
               dir + ".ca/)";
    }
  }
  return "";
}

}  // namespace

std::string SecurityProblem(const SecurityOptions& s) {
  if (!s.enabled()) return "";
  if (std::string ca_key = CaKeyInside(s.dir); !ca_key.empty()) return ca_key;
  if (s.identity.empty() || s.identity.find('/') != std::string::npos || s.identity == "." || s.identity == "..")
    return "security identity '" + s.identity + "' is not a participant name";
  std::string why;
  const X509Ptr id_ca = ReadCert(s.IdentityCa(), &why);
  if (!id_ca) return why;
  const X509Ptr perm_ca = ReadCert(s.PermissionsCa(), &why);
  if (!perm_ca) return why;
  const X509Ptr cert = ReadCert(s.Certificate(), &why);
  if (!cert) return why;
  why = Verify(cert.get(), id_ca.get(), s.Certificate(), s.IdentityCa());
  if (!why.empty()) return why;
  {
    BioPtr b(BIO_new_file(s.PrivateKey().c_str(), "r"));
    if (!b) return s.PrivateKey() + ": cannot be read";
    KeyPtr key(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
    if (!key) return s.PrivateKey() + ": not a PEM private key (" + OpensslError() + ")";
    if (X509_check_private_key(cert.get(), key.get()) != 1)
      return s.PrivateKey() + ": does not match " + s.Certificate();
  }
  why = VerifySigned(s.Governance(), perm_ca.get(), s.PermissionsCa());
  if (!why.empty()) return why;
  std::string grants;
  why = VerifySigned(s.Permissions(), perm_ca.get(), s.PermissionsCa(), &grants);
  if (!why.empty()) return why;
  return ValidityProblem(s.Permissions(), grants);
}

}  // namespace coplan
